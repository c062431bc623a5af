"""PPO, the model-free baseline: TorchRL's clipped loss and GAE over the same discrete action tables."""
