"""The cases of the stability matrix: cheap 2D rhomboid impacts on a small fixed target, each
pushing one setting to an extreme (grazing incidence, speed, spacing, time step, thin target,
chip forming, many impacts)."""

from __future__ import annotations

from dataclasses import dataclass, field

# a square tool-steel particle (row 2 of data/rhomboid_impacts_al6061.csv) on a fixed
# 10 x 4 mm Al6061-T6 target: the automatic target would grow with the impact energy and make
# the 500 m/s cases cost a hundred times the others.  The clumping stop is on here (it is off
# in scenes by default: row 8 clumps in its chip root at 40 and 60 um and still conserves energy)
BASE = {"angularity_deg": 45.0, "long_diagonal_m": 4.75e-3, "speed_mps": 45.0, "alpha_deg": 90.0,
        "theta_deg": 0.0, "spacing_m": 120e-6, "target_width_m": 10e-3, "target_depth_m": 4e-3,
        "max_time_s": 100e-6, "dump_every": 10**8, "clump_fraction": 0.3}

SPEEDS = [10.0, 45.0, 150.0, 500.0]
ANGLES = [5.0, 10.0, 15.0, 51.0, 90.0]
CFLS = [0.3, 0.6, 1.0, 1.5]
SPACINGS_UM = [60.0, 90.0, 120.0]


@dataclass(frozen=True)
class Case:
    name: str
    group: str                    # which map or table row it belongs to
    settings: dict                # RhomboidImpact fields over BASE
    sequence: dict | None = None  # SequenceImpacts fields: a many-impact run
    axes: dict = field(default_factory=dict)    # the coordinates of the case in its map

    def impact_settings(self) -> dict:
        return {**BASE, **self.settings}


def _cfl_settings(cfl: float, limit: float = 1.0) -> dict:
    # up to 1.0 the step follows the CFL condition; past it the step is fixed at that multiple
    # of h / c_L and the cfl_limit check watches it
    return {"cfl": cfl} if cfl <= 1.0 else {"fixed_step_cfl": cfl, "cfl_limit": limit}


def full_matrix() -> list[Case]:
    cases = []
    for v in SPEEDS:
        for a in ANGLES:
            cases.append(Case(f"v{v:g}_a{a:g}", "speed x angle", {"speed_mps": v, "alpha_deg": a},
                              axes={"speed_mps": v, "alpha_deg": a}))
    for dx in SPACINGS_UM:
        for c in CFLS:
            cases.append(Case(f"dx{dx:g}_cfl{c:g}", "cfl x spacing", {"spacing_m": 1e-6 * dx, **_cfl_settings(c)},
                              axes={"spacing_um": dx, "cfl": c}))
    # past the limit with the cfl_limit check relaxed: which guard stops the blow-up
    for c, limit in [(1.5, 10.0), (3.0, 10.0)]:
        cases.append(Case(f"dx120_cfl{c:g}_limit{limit:g}", "past the limit", _cfl_settings(c, limit),
                          axes={"spacing_um": 120.0, "cfl": c}))
    for layers in (3, 6):
        for v in (45.0, 150.0, 500.0):
            cases.append(Case(f"thin{layers}_v{v:g}", "thin target",
                              {"speed_mps": v, "target_depth_m": layers * 120e-6},
                              axes={"layers": layers, "speed_mps": v}))
    for k in (0.01, 0.001):
        cases.append(Case(f"soft{k:g}_v150", "soft contact", {"speed_mps": 150.0, "stiffness_factor": k},
                          axes={"stiffness_factor": k, "speed_mps": 150.0}))
    for dx in (60.0, 120.0):
        cases.append(Case(f"row8_dx{dx:g}", "chip forming (row 8)",
                          {"speed_mps": 45.0, "alpha_deg": 51.0, "theta_deg": 39.0, "spacing_m": 1e-6 * dx},
                          axes={"spacing_um": dx}))
    # the remedies the diagnostics name, applied to the cases they stopped (30 us: the contact
    # is over by then, and ejected fragments would shrink the step of a longer run 10-30x)
    for v, a in [(500.0, 15.0), (500.0, 51.0), (500.0, 90.0)]:
        cases.append(Case(f"v{v:g}_a{a:g}_as0.3", "remedy: artificial stress",
                          {"speed_mps": v, "alpha_deg": a, "artificial_stress": 0.3, "max_time_s": 30e-6},
                          axes={"speed_mps": v, "alpha_deg": a}))
    # six impacts in three launch groups, with a restart after each: each group when the one
    # before has left (after_previous), the second of a group one long diagonal plus a spacing
    # behind the first (clear of it); the automatic group time (0.33 ms) only limits how long a
    # group may wait and run, so it costs nothing where the erodents leave sooner
    cases.append(Case("sequence6_v45_a90", "many impacts", {"speed_mps": 45.0},
                      sequence={"n_erodents": 6, "group_size": 2, "impact_width_m": 3e-3, "seed": 7},
                      axes={"erodents": 6}))
    # two erodents of one group in line (100 um impact width): the second meets the first as it
    # rebounds, the stiff erodent-erodent contact that runs in substeps (docs/fix_erodent.md)
    for v in (45.0, 150.0):
        cases.append(Case(f"pair_v{v:g}", "erodent collisions", {"speed_mps": v},
                          sequence={"n_erodents": 2, "group_size": 2, "impact_width_m": 1e-4, "seed": 3},
                          axes={"speed_mps": v}))
    return cases


BASE_TARGET = {"target_width_m": BASE["target_width_m"], "target_depth_m": BASE["target_depth_m"]}


def quick_matrix() -> list[Case]:
    """The fast subset the test suite runs: a few seconds each at 120 um on a 6 x 2.4 mm target."""
    small = {"target_width_m": 6e-3, "target_depth_m": 2.4e-3, "max_time_s": 40e-6}
    return [
        Case("quick_v45_a90", "quick", {**small, "speed_mps": 45.0}),
        Case("quick_v45_a10", "quick", {**small, "speed_mps": 45.0, "alpha_deg": 10.0}),
        Case("quick_cfl1", "quick", {**small, **_cfl_settings(1.0)}),
        Case("quick_cfl1.5", "quick", {**small, **_cfl_settings(1.5)}),
        Case("quick_cfl3_limit10", "quick", {**small, **_cfl_settings(3.0, 10.0)}),
        Case("quick_thin3_v500", "quick", {**small, "speed_mps": 500.0, "target_depth_m": 360e-6}),
        Case("quick_soft_v150", "quick", {**small, "speed_mps": 150.0, "stiffness_factor": 0.001}),
        Case("quick_v500_a90", "quick", {**BASE_TARGET, "speed_mps": 500.0, "max_time_s": 40e-6}),
        Case("quick_v500_a90_as0.3", "quick", {**BASE_TARGET, "speed_mps": 500.0, "max_time_s": 40e-6,
                                                "artificial_stress": 0.3}),
    ]
