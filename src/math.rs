//! The simulation's transcendental functions, from the `libm` crate: the same bits on every
//! platform. `f64::sin` and its kin call the platform's C library (glibc on Linux, another on
//! macOS, a port of musl's in a browser), which differ in the last bit for some arguments; a
//! quantised encoder or a switching rule turns such a bit into a different run. Through these,
//! the desktop, Python and the web page compute the same runs bit for bit (docs/web.md). rapier
//! and glam do the same through rapier's `enhanced-determinism` feature.

/// sin x and cos x.
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// sin x.
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// cos x.
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// atan2(y, x), in (−π, π].
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// eˣ.
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// eˣ − 1, exact near 0.
pub fn exp_m1(x: f64) -> f64 {
    libm::expm1(x)
}

/// ln x.
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// ln(1 + x), exact near 0.
pub fn ln_1p(x: f64) -> f64 {
    libm::log1p(x)
}

/// tanh x.
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}

/// √(x² + y²) without overflow.
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}
