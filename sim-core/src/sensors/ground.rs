//! Ground sensors: three floor samples 3 cm ahead of the centre, 9 mm apart.

use super::noisy;
use crate::params::GROUND_SENSOR_OFFSETS_M;
use crate::rng::Rng;
use glam::DVec2;

/// Grey level of the reference colours (0.299 R + 0.587 G + 0.114 B) / 255.
pub mod grey {
    /// BLACK.
    pub const BLACK: f64 = 0.0;
    /// GRAY50 = (127, 127, 127).
    pub const GRAY50: f64 = 127.0 / 255.0;
    /// WHITE.
    pub const WHITE: f64 = 1.0;
}

/// Readings (left, centre, right) of a robot at `p` facing the unit vector `facing`: the floor's grey
/// level at each sensor point plus uniform noise, clamped to [0, 1].
pub fn sense<F: Fn(DVec2) -> f64>(
    p: DVec2,
    facing: DVec2,
    floor: &F,
    noise: f64,
    rng: &mut Rng,
) -> [f64; 3] {
    let (c, s) = (facing.x, facing.y);
    let mut out = [0.0; 3];
    for (v, (x, y)) in out.iter_mut().zip(GROUND_SENSOR_OFFSETS_M) {
        let at = p + DVec2::new(c * x - s * y, s * x + c * y);
        *v = noisy(floor(at), noise, rng);
    }
    out
}
