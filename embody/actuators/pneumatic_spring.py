"""A pneumatic cylinder in series with a tension-only spring on a wire (the paper's VAS and GAS muscles).

The cylinder drives a piston on a slide joint fixed to the segment of the `origin` mount. A spatial tendon runs
from the piston over the `route` wraps to the `insertion`; it carries the spring, and a dead-band from (almost)
0 to L0 makes it a wire that only pulls. The slide joint is what puts spring and actuator in series (on one
tendon they would act in parallel). Slide q = 0 is the cylinder's extended end stop; negative q retracts the
piston and pulls the wire, so negative force pulls, as in MuJoCo's sign convention. A positive force drives the
piston back to its extended stop: a wire cannot push, so it only lets the wire go slack (docs/physics.md).

MuJoCo damps a tendon even inside its spring's dead-band, and a damper on a wire that shortens fast would push.
So `before_substep` sets each wire's damping before every physics substep: none while slack, and while taut at
most what keeps the pull k·x + c·v from going below zero.

The dead-band starts at `NOT_A_CABLE`, not at 0: from 4.1 on, MuJoCo reads `springlength="0 L0"` as a cable and
caps its damper by the spring's force, a different law from 4.0's. The wire keeps one law on every version.
"""

from __future__ import annotations

from typing import Annotated, Literal

import mujoco
from pydantic import Field, model_validator

from embody.actuators.base import ActuatorConfig, Solref
from embody.components import SIDES, Actuator, BuildContext

NOT_A_CABLE = 1e-6  # [m] the dead-band's lower end: far below any wire's length, and not MuJoCo's cable mark 0


class PneumaticSpringConfig(ActuatorConfig):
    """Defaults are the paper's VAS; GAS sets its own route, stiffness and levels."""

    type: Literal["pneumatic_spring"] = "pneumatic_spring"
    origin: str = Field("vas.origin", description="site mount where the piston starts")
    route: list[str] = Field(
        ["knee.wrap@knee.front"],
        description="mounts the wire passes: a site, or a wrap geom with the site of the side it takes, 'geom@site'",
    )
    insertion: str = "vas.insertion"
    stiffness: float = Field(8000.0, ge=0, le=1e6, description="series spring [N/m]")
    damping: float = Field(100.0, ge=0, le=1e4, description="series damper [N·s/m]")
    slack: float = Field(
        0.0, ge=-0.1, le=0.1, description="wire length beyond the standing-pose length before it pulls [m]"
    )
    travel: float = Field(
        0.08, gt=0, le=0.5, description="piston stroke [m]; must let the wire stretch to the largest pull level"
    )
    pulls: str = Field("knee extension", description="what a pull does to the joints, in words")
    piston_mass: float = Field(0.013, gt=0, le=10, description="piston and rod mass [kg]")
    piston_armature: float = Field(
        0.5, ge=0, le=100, description="reflected inertia of the cylinder's air and rod [kg]"
    )
    piston_damping: float = Field(100.0, ge=0, le=1e4, description="cylinder viscous friction [N·s/m]")
    limit_solref: Solref = Field((0.002, 1.0), description="end-stop stiffness (time constant, damping ratio)")
    levels: list[Annotated[float, Field(ge=-1e4, le=1e4)]] = Field([400.0, 0.0, -400.0], min_length=1, max_length=16)

    def driven_mounts(self) -> list[str]:
        """The site where the piston sits."""
        return [self.origin]

    @model_validator(mode="after")
    def _stroke_reaches_every_pull(self) -> PneumaticSpringConfig:
        """At the standing pose a pull of F stretches the spring F/k (plus any slack) before the wire holds it."""
        pull = max((-f for f in self.levels if f < 0), default=0.0)
        if self.stiffness > 0 and pull > 0:
            needed = pull / self.stiffness + max(self.slack, 0.0)
            if self.travel < 1.1 * needed:
                raise ValueError(
                    f"travel {self.travel} m cannot transmit a {pull:g} N pull through a {self.stiffness:g} N/m "
                    f"spring: the spring stretches {needed * 1000:.0f} mm; give at least {1.1 * needed:.3f} m"
                )
        return self


class PneumaticSpring(Actuator):
    """Adds a piston, a wire and a cylinder force per side."""

    def __init__(self, name: str, config: PneumaticSpringConfig) -> None:
        self.name, self.config = name, config
        # Per wire, set by `bind`: tendon id, rest length, and its (sparse Jacobian entry, dof) pairs.
        self._plan: list[tuple[int, float, tuple[tuple[int, int], ...]]] = []
        self._dt = 0.0

    def describe(self, level: float) -> str:
        """What `level` does on the right leg, in words."""
        if level < 0:
            return f"pull: {self.config.pulls}"
        if level > 0:
            return "push: wire slack"
        return "off"

    def bind(self, model: mujoco.MjModel) -> None:
        """Remember the compiled wires' ids and rest lengths for `before_substep`."""
        self._plan = []
        for name in self.tendon_names():
            w = model.tendon(name).id
            entries = range(model.ten_J_rowadr[w], model.ten_J_rowadr[w] + model.ten_J_rownnz[w])
            pairs = tuple((j, int(model.ten_J_colind[j])) for j in entries)
            self._plan.append((w, float(model.tendon_lengthspring[w, 1]), pairs))
        self._dt = float(model.opt.timestep)

    def before_substep(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Give each wire the damping that makes its pull max(0, k·x + c·v): a wire transmits no push.

        Slack (x <= 0): none. Taut and shortening faster than the spring can follow (k·x + c·v < 0): k·x / -v,
        so the pull is zero and the damper still only dissipates. The wire's velocity is the last forward pass's
        Jacobian times the current qvel, so an impact that reverses it within a substep is seen at once.
        """
        # Scalar loops: with two wires of a few Jacobian entries each, numpy's per-call overhead was 4x the work.
        k, c, dt = self.config.stiffness, self.config.damping, self._dt
        jac, qvel, length, damping = data.ten_J, data.qvel, data.ten_length, model.tendon_damping
        for w, rest, pairs in self._plan:
            speed = sum(float(jac[j]) * float(qvel[dof]) for j, dof in pairs)
            stretch = float(length[w]) + speed * dt - rest
            if stretch <= 0:
                damping[w] = 0.0
            elif -speed * c > k * stretch:  # shortening too fast: only then is -speed > 0, so no division by 0
                damping[w] = k * stretch / -speed
            else:
                damping[w] = c

    def tendon_names(self) -> list[str]:
        """The wire tendons, right side first; `compose` sets their rest length on the standing pose."""
        return [f"{self.name}_wire_{side}" for side in SIDES]

    def build(self, ctx: BuildContext) -> list[str]:
        """Add pistons, wires and cylinder actuators; return the actuator names, right side first."""
        c = self.config
        names = []
        for side in SIDES:
            origin = ctx.spec.site(ctx.mounts.get(side, c.origin))
            segment = origin.parent
            piston = segment.add_body(name=f"{self.name}_piston_{side}", pos=list(origin.pos))
            piston.explicitinertial = True
            piston.mass = c.piston_mass
            piston.inertia = [1e-6, 1e-6, 1e-6]
            piston.ipos = [0, 0, 0]
            slide = piston.add_joint(
                name=f"{self.name}_piston_{side}",
                type=mujoco.mjtJoint.mjJNT_SLIDE,
                axis=[0, 0, -1],
                limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                range=[-c.travel, 0.0],
                armature=c.piston_armature,
                damping=[c.piston_damping, 0, 0],
                solref_limit=list(c.limit_solref),
            )
            piston.add_geom(
                type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                size=[0.01, 0.02, 0],
                pos=[0, 0, 0.02],
                contype=0,
                conaffinity=0,
                rgba=[0.7, 0.7, 0.7, 1],
            )
            anchor = piston.add_site(name=f"{self.name}_anchor_{side}", size=[0.006, 0, 0])
            wire = ctx.spec.add_tendon(
                name=f"{self.name}_wire_{side}",
                stiffness=[c.stiffness, 0, 0],
                damping=[c.damping, 0, 0],
                width=0.003,
                rgba=[0.95, 0.8, 0.2, 1],
            )
            wire.wrap_site(anchor.name)
            for point in c.route:
                wrap, _, sidesite = point.partition("@")
                if sidesite:
                    wire.wrap_geom(ctx.mounts.get(side, wrap), ctx.mounts.get(side, sidesite))
                else:
                    wire.wrap_site(ctx.mounts.get(side, wrap))
            wire.wrap_site(ctx.mounts.get(side, c.insertion))
            names.append(f"{self.name}_{side}")
            ctx.spec.add_actuator(
                name=names[-1],
                target=slide.name,
                trntype=mujoco.mjtTrn.mjTRN_JOINT,
                gear=[1, 0, 0, 0, 0, 0],
                ctrllimited=mujoco.mjtLimited.mjLIMITED_TRUE,
                ctrlrange=[min(c.levels), max(c.levels)],
            )
        return names

    def after_compile(self, spec: mujoco.MjSpec, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """At the standing pose: make each wire tension-only beyond its current length plus `slack`."""
        for tendon in self.tendon_names():
            length = float(data.ten_length[model.tendon(tendon).id])
            spec.tendon(tendon).springlength = [NOT_A_CABLE, length + self.config.slack]


def make_pneumatic_spring(name: str, config: PneumaticSpringConfig) -> PneumaticSpring:
    """Factory registered under `pneumatic_spring`."""
    return PneumaticSpring(name, config)
