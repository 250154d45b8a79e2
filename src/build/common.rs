//! What every generator shares: the particle cap, the axes and volumes of
//! 2D and 3D particles, and how numbers are shown in messages.

/// Most particles one scene may hold (a guard against typos like `count = [1e6, 1e6, 1]`).
pub const MAX_PARTICLES: u64 = 50_000_000;

/// Formats a number for a message: plain for ordinary magnitudes, scientific
/// otherwise (`-3`, `0.25`, `1e-6`, `2.5e9`).
pub fn num(x: f64) -> String {
    // 9 significant digits: enough to show a value as written, not round-off.
    let x: f64 = format!("{x:.8e}").parse().unwrap_or(x);
    let a = x.abs();
    if x == 0.0 || (1e-4..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The number-mean diameter 2 Σ R / n of particles of radii `radii` (0 for none).
pub fn mean_diameter(radii: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = radii.fold((0.0, 0usize), |(s, n), r| (s + r, n + 1));
    2.0 * sum / n.max(1) as f64
}

/// The extent (lowest and highest surface point) of `particles` along `axis`.
pub fn span<'a>(
    particles: impl IntoIterator<Item = &'a grit_mechanical::setup::ParticleSpec>,
    axis: usize,
) -> (f64, f64) {
    particles
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (
                lo.min(p.position[axis] - p.radius),
                hi.max(p.position[axis] + p.radius),
            )
        })
}

/// The axes a particle moves along: x and z in 2D (the x–z plane), all three in 3D.
pub fn axes(two_d: bool) -> &'static [usize] {
    if two_d { &[0, 2] } else { &[0, 1, 2] }
}

/// Volume (area in 2D, per unit thickness) of a particle of radius `r`.
pub fn particle_volume(two_d: bool, r: f64) -> f64 {
    if two_d {
        std::f64::consts::PI * r * r
    } else {
        4.0 / 3.0 * std::f64::consts::PI * r * r * r
    }
}

/// The densest packing fraction of equal particles: hexagonal discs
/// (π/(2√3) ≈ 0.9069) in 2D, fcc spheres (π/(3√2) ≈ 0.7405) in 3D.
pub fn closest_packing(two_d: bool) -> f64 {
    if two_d { 0.9069 } else { 0.7405 }
}

pub(crate) const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];
