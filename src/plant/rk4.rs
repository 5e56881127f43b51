//! The classic fourth-order Runge–Kutta step for a fixed-size state.

/// Advances `x` from `t` to `t + dt` along `f(t, x)`.
pub fn rk4<const N: usize>(
    x: [f64; N],
    t: f64,
    dt: f64,
    f: impl Fn(f64, &[f64; N]) -> [f64; N],
) -> [f64; N] {
    let add = |a: &[f64; N], k: &[f64; N], h: f64| -> [f64; N] {
        std::array::from_fn(|i| a[i] + h * k[i])
    };
    let k1 = f(t, &x);
    let k2 = f(t + 0.5 * dt, &add(&x, &k1, 0.5 * dt));
    let k3 = f(t + 0.5 * dt, &add(&x, &k2, 0.5 * dt));
    let k4 = f(t + dt, &add(&x, &k3, dt));
    std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fourth_order_on_exponential_decay() {
        // x' = −x: the global error of RK4 falls 16× when dt halves.
        let error = |dt: f64| {
            let mut x = [1.0];
            let n = (1.0 / dt).round() as usize;
            for i in 0..n {
                x = rk4(x, i as f64 * dt, dt, |_, x| [-x[0]]);
            }
            (x[0] - (-1.0f64).exp()).abs()
        };
        let ratio = error(0.1) / error(0.05);
        assert!((ratio - 16.0).abs() < 1.0, "ratio = {ratio}");
    }
}
