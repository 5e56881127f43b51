//! The telemetry table of SPEC F: one [`Row`] per step, written as CSV with fixed column names.

use std::fmt::Write as _;
use std::io::Write;

/// Defines the column enum and its names together, so that they cannot drift apart.
macro_rules! columns {
    ($($variant:ident => $name:literal,)*) => {
        /// A telemetry column (SPEC F), addressed by type rather than by name.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Column {
            $(
                #[doc = concat!("`", $name, "`")]
                $variant,
            )*
        }

        /// The CSV column names, in the order of SPEC F (the order of [`Column`]).
        pub const COLUMNS: [&str; [$($name),*].len()] = [$($name),*];

        impl Column {
            /// Every column, in CSV order.
            pub const ALL: [Column; COLUMNS.len()] = [$(Column::$variant),*];
        }
    };
}

columns! {
    T => "t",
    X => "x",
    Y => "y",
    Theta => "theta",
    XRef => "x_ref",
    YRef => "y_ref",
    ThetaRef => "theta_ref",
    EX => "e_x",
    EY => "e_y",
    ETheta => "e_theta",
    EPos => "e_pos",
    V => "v",
    VLat => "v_lat",
    Omega => "omega",
    XIcr => "x_icr",
    YIcr => "y_icr",
    TauRight => "tau_right",
    TauLeft => "tau_left",
    VCmd => "v_cmd",
    OmegaCmd => "omega_cmd",
    FV => "f_v",
    FOmega => "f_omega",
    FVHat => "f_v_hat",
    FOmegaHat => "f_omega_hat",
    MuTrue => "mu_true",
    Slip1 => "slip_1",
    Slip2 => "slip_2",
    Slip3 => "slip_3",
    Slip4 => "slip_4",
    GammaUsed => "gamma_used",
}

impl Column {
    /// The CSV header name.
    pub fn name(self) -> &'static str {
        COLUMNS[self as usize]
    }

    /// The column of a CSV header name.
    pub fn from_name(name: &str) -> Option<Self> {
        COLUMNS
            .iter()
            .position(|c| *c == name)
            .map(|i| Self::ALL[i])
    }
}

/// One instant of a run, in SI units. `None` is an empty cell: the quantity does not apply.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row {
    /// Time [s].
    pub t: f64,
    /// Pose of the reference point [m, m, rad]; θ not wrapped.
    pub pose: [f64; 3],
    /// Reference pose (regulation: the target).
    pub reference: [f64; 3],
    /// q − q_r in the world frame.
    pub error: [f64; 3],
    /// |p − p_r| [m].
    pub e_pos: f64,
    /// Forward body velocity [m/s].
    pub v: f64,
    /// Lateral body velocity [m/s].
    pub v_lat: f64,
    /// Yaw rate [rad/s].
    pub omega: f64,
    /// ICR in the body frame (B2), where |ω| ≥ 0.05 rad/s.
    pub icr: Option<[f64; 2]>,
    /// Applied torques [τ_right, τ_left] [N m].
    pub torque: Option<[f64; 2]>,
    /// Velocity command [v, ω].
    pub velocity_command: Option<[f64; 2]>,
    /// True lumped disturbance f (A14), (D8).
    pub disturbance: Option<[f64; 2]>,
    /// The GESO's estimate f̂.
    pub disturbance_estimate: Option<[f64; 2]>,
    /// Skid velocity (D7) [m/s].
    pub mu_true: f64,
    /// Wheel slips (D7) [rad/s].
    pub slips: [Option<f64>; 4],
    /// |v_x ω| after velocity scaling (B35) [m/s²].
    pub gamma_used: Option<f64>,
}

/// Yaw rates below this leave the ICR undefined in the telemetry [rad/s] (SPEC F).
pub const ICR_MIN_YAW_RATE: f64 = 0.05;

fn pair(p: Option<[f64; 2]>) -> [Option<f64>; 2] {
    p.map_or([None, None], |[a, b]| [Some(a), Some(b)])
}

impl Row {
    /// The cells in [`COLUMNS`] order.
    pub fn cells(&self) -> [Option<f64>; 30] {
        let [x_icr, y_icr] = pair(self.icr);
        let [tau_r, tau_l] = pair(self.torque);
        let [v_cmd, w_cmd] = pair(self.velocity_command);
        let [f_v, f_w] = pair(self.disturbance);
        let [fh_v, fh_w] = pair(self.disturbance_estimate);
        let [p0, p1, p2] = self.pose.map(Some);
        let [r0, r1, r2] = self.reference.map(Some);
        let [e0, e1, e2] = self.error.map(Some);
        let [s1, s2, s3, s4] = self.slips;
        [
            Some(self.t),
            p0,
            p1,
            p2,
            r0,
            r1,
            r2,
            e0,
            e1,
            e2,
            Some(self.e_pos),
            Some(self.v),
            Some(self.v_lat),
            Some(self.omega),
            x_icr,
            y_icr,
            tau_r,
            tau_l,
            v_cmd,
            w_cmd,
            f_v,
            f_w,
            fh_v,
            fh_w,
            Some(self.mu_true),
            s1,
            s2,
            s3,
            s4,
            self.gamma_used,
        ]
    }

    /// The row whose [`Row::cells`] are `cells` (its inverse).
    pub fn from_cells(c: [Option<f64>; 30]) -> Self {
        let value = |i: usize| c[i].unwrap_or(f64::NAN);
        let pair = |i: usize| c[i].zip(c[i + 1]).map(|(a, b)| [a, b]);
        Self {
            t: value(0),
            pose: [value(1), value(2), value(3)],
            reference: [value(4), value(5), value(6)],
            error: [value(7), value(8), value(9)],
            e_pos: value(10),
            v: value(11),
            v_lat: value(12),
            omega: value(13),
            icr: pair(14),
            torque: pair(16),
            velocity_command: pair(18),
            disturbance: pair(20),
            disturbance_estimate: pair(22),
            mu_true: value(24),
            slips: [c[25], c[26], c[27], c[28]],
            gamma_used: c[29],
        }
    }

    /// The ICR (B2) of body velocities (v_x, v_y, ω), or `None` while |ω| < 0.05 rad/s.
    pub fn icr_of(v_x: f64, v_y: f64, omega: f64) -> Option<[f64; 2]> {
        (omega.abs() >= ICR_MIN_YAW_RATE).then(|| [-v_y / omega, v_x / omega])
    }
}

/// Writes rows as CSV; numbers use Rust's shortest round-trip form, so output is reproducible
/// byte for byte.
pub struct CsvWriter<W: Write> {
    inner: csv::Writer<W>,
    text: String,
}

impl<W: Write> CsvWriter<W> {
    /// Starts a table on `out` and writes the header.
    pub fn new(out: W) -> csv::Result<Self> {
        let mut inner = csv::Writer::from_writer(out);
        inner.write_record(COLUMNS)?;
        Ok(Self {
            inner,
            text: String::new(),
        })
    }

    /// Appends one row.
    pub fn write(&mut self, row: &Row) -> csv::Result<()> {
        for cell in row.cells() {
            self.text.clear();
            if let Some(v) = cell {
                write!(self.text, "{v}").expect("writing to a String cannot fail");
            }
            self.inner.write_field(&self.text)?;
        }
        self.inner.write_record(None::<&[u8]>)
    }

    /// Flushes everything written so far.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_follow_spec_f() {
        let joined = COLUMNS.join(",");
        assert_eq!(
            joined,
            "t,x,y,theta,x_ref,y_ref,theta_ref,e_x,e_y,e_theta,e_pos,v,v_lat,omega,x_icr,y_icr,\
             tau_right,tau_left,v_cmd,omega_cmd,f_v,f_omega,f_v_hat,f_omega_hat,mu_true,\
             slip_1,slip_2,slip_3,slip_4,gamma_used"
        );
    }

    #[test]
    fn empty_cells_and_round_trip_numbers() {
        let row = Row {
            t: 0.1,
            pose: [1.0 / 3.0, -2.0, 0.0],
            torque: Some([250.0, -250.0]),
            ..Default::default()
        };
        let mut out = Vec::new();
        let mut w = CsvWriter::new(&mut out).unwrap();
        w.write(&row).unwrap();
        w.flush().unwrap();
        drop(w);
        let text = String::from_utf8(out).unwrap();
        let line = text.lines().nth(1).unwrap();
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), 30);
        assert_eq!(
            cells[1].parse::<f64>().unwrap(),
            1.0 / 3.0,
            "exact round trip"
        );
        assert_eq!(cells[14], "", "no ICR at ω = 0");
        assert_eq!(cells[16], "250");
    }

    #[test]
    fn icr_follows_b2() {
        assert_eq!(Row::icr_of(1.0, 0.2, 2.0), Some([-0.1, 0.5]));
        assert_eq!(Row::icr_of(1.0, 0.2, 0.01), None);
        // v_x / y_ICR = −v_y / x_ICR = ω
        let [x, y] = Row::icr_of(0.7, -0.3, -1.5).unwrap();
        assert!((0.7 / y + 1.5).abs() < 1e-12 && (0.3 / x + 1.5).abs() < 1e-12);
    }
}
