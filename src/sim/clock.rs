//! The simulation clock. Step k happens at t_k = k·dt, taken as the f64 nearest to the decimal
//! product, so that the telemetry writes `0.009`, not `0.009000000000000001`, and a join on time
//! or a test of `t == 5.0` works.

/// Time of every step of a run at a fixed `dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    dt: f64,
    /// dt = mantissa / scale exactly in decimal (`0.001` = 1 / 1000), when it is that short.
    decimal: Option<(u64, f64)>,
}

/// Integers up to this are exact in f64.
const EXACT: u64 = 1 << 53;

impl Clock {
    /// The clock of step `dt` [s].
    pub fn new(dt: f64) -> Self {
        let text = format!("{dt}");
        let (int, frac) = text.split_once('.').unwrap_or((&text, ""));
        let decimal = format!("{int}{frac}")
            .parse::<u64>()
            .ok()
            .filter(|&m| m < EXACT && frac.len() <= 22)
            .map(|m| (m, 10f64.powi(frac.len() as i32)));
        Self { dt, decimal }
    }

    /// t_k [s]. A quotient of two exact integers is correctly rounded, so this is the f64 nearest
    /// to k·dt in decimal; beyond 2^53 it falls back to k as f64 · dt.
    pub fn at(&self, k: u64) -> f64 {
        match self.decimal {
            Some((m, scale)) => match k.checked_mul(m).filter(|&p| p < EXACT) {
                Some(p) => p as f64 / scale,
                None => k as f64 * self.dt,
            },
            None => k as f64 * self.dt,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_step_time_prints_as_its_decimal() {
        for (dt, text) in [
            (1e-3, "0.001"),
            (5e-4, "0.0005"),
            (1e-5, "0.00001"),
            (0.002, "0.002"),
        ] {
            let clock = Clock::new(dt);
            let (int, frac) = text.split_once('.').unwrap();
            let m: u64 = format!("{int}{frac}").parse().unwrap();
            for k in (0..100_000u64).step_by(7) {
                let expected = decimal(k * m, frac.len());
                assert_eq!(format!("{}", clock.at(k)), expected, "dt = {dt}, k = {k}");
            }
        }
        // The naive product carries noise: the reason for the clock.
        assert_eq!(format!("{}", 9.0 * 1e-3), "0.009000000000000001");
        assert_eq!(format!("{}", Clock::new(1e-3).at(9)), "0.009");
    }

    /// n × 10^-places as a person writes it.
    fn decimal(n: u64, places: usize) -> String {
        let s = format!("{n:0>width$}", width = places + 1);
        let (int, frac) = s.split_at(s.len() - places);
        let frac = frac.trim_end_matches('0');
        if frac.is_empty() {
            int.to_string()
        } else {
            format!("{int}.{frac}")
        }
    }
}
