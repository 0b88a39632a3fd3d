//! Geometry of the quadrotor as drawn in 3D: a plus-configuration airframe with four rotor discs,
//! in body axes (x forward, y right, z down), sized by the arm length.

/// Line strips (each a list of points, m) of the airframe: two arms, four rotor rings and a short
/// "nose" marking +x, so that attitude reads at a glance.
pub fn strips(arm_length: f32) -> Vec<Vec<[f32; 3]>> {
    let rotor_radius = 0.45 * arm_length;
    // Rotor 1 front (+x), 2 right (+y), 3 back, 4 left: the plus layout of eqs. 7–10.
    let hubs = [
        [arm_length, 0.0],
        [0.0, arm_length],
        [-arm_length, 0.0],
        [0.0, -arm_length],
    ];
    let mut strips = vec![
        vec![[arm_length, 0.0, 0.0], [-arm_length, 0.0, 0.0]],
        vec![[0.0, arm_length, 0.0], [0.0, -arm_length, 0.0]],
        vec![[0.0, 0.0, 0.0], [0.0, 0.0, 0.3 * arm_length]],
        vec![[arm_length, 0.0, -0.05], [arm_length + rotor_radius * 1.4, 0.0, -0.05]],
    ];
    const SEGMENTS: usize = 24;
    for [cx, cy] in hubs {
        strips.push(
            (0..=SEGMENTS)
                .map(|i| {
                    let a = i as f32 / SEGMENTS as f32 * std::f32::consts::TAU;
                    [
                        cx + rotor_radius * a.cos(),
                        cy + rotor_radius * a.sin(),
                        -0.03 * arm_length,
                    ]
                })
                .collect(),
        );
    }
    strips
}
