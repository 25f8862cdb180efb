# The stability suite of the core (Testing/Core/avolStabilityTest.cxx): hard cases that try to
# break the ray caster (plateaus, degenerate rays and cameras, geometry and data extremes,
# determinism, continuity, reference agreement, a seeded randomized property test).
# AVOL_STRESS_ITERATIONS=n runs the property test longer; AVOL_WATCHDOG_SECONDS bounds a render.
avol_core_test(avolStabilityTest)
