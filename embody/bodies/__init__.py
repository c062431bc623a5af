"""Body types: kinematic trees with masses, contacts and named mounts."""
