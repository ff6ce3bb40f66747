"""The standard galaxy's potential parameters (SPEC.md section 6; pitch angle in degrees, pattern
speed in km/s/kpc), shared by the reference scripts, which otherwise restate the physics
independently of the Rust code."""

STANDARD_POTENTIAL = {
    "core_radius": 1.0,
    "v_max": 220.0,
    "pitch_angle_deg": 10.0,
    "strength": 0.1,
    "reference_radius": 0.9,
    "pattern_speed": 26.1,
    "ramp_time": 0.0,
}
