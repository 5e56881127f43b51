//! The telemetry table of docs/model.md F: one [`Row`] per step, with typed columns that know their
//! names, units and MCAP channels. [`super::export`] writes it.

/// Defines the column enum with each column's name, unit, meaning and MCAP channel together, so
/// that they cannot drift apart.
macro_rules! columns {
    ($($variant:ident => $name:literal, $unit:literal, $meaning:literal, $group:literal,)*) => {
        /// A telemetry column (docs/model.md F), addressed by type rather than by name.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Column {
            $(
                #[doc = concat!("`", $name, "` [", $unit, "]: ", $meaning)]
                $variant,
            )*
        }

        /// The CSV column names, in the order of docs/model.md F (the order of [`Column`]).
        pub const COLUMNS: [&str; [$($name),*].len()] = [$($name),*];

        impl Column {
            /// Every column, in CSV order.
            pub const ALL: [Column; COLUMNS.len()] = [$(Column::$variant),*];

            /// Its SI unit.
            pub fn unit(self) -> &'static str {
                [$($unit),*][self as usize]
            }

            /// What it is.
            pub fn meaning(self) -> &'static str {
                [$($meaning),*][self as usize]
            }

            /// The MCAP channel (topic without the slash) that carries it.
            pub fn group(self) -> &'static str {
                [$($group),*][self as usize]
            }
        }
    };
}

columns! {
    T => "t", "s", "time", "time",
    X => "x", "m", "pose of the reference point", "pose",
    Y => "y", "m", "pose of the reference point", "pose",
    Theta => "theta", "rad", "heading, not wrapped", "pose",
    XRef => "x_ref", "m", "reference pose (regulation: the target)", "reference",
    YRef => "y_ref", "m", "reference pose", "reference",
    ThetaRef => "theta_ref", "rad", "reference heading", "reference",
    EX => "e_x", "m", "q − q_r, world frame", "errors",
    EY => "e_y", "m", "q − q_r, world frame", "errors",
    ETheta => "e_theta", "rad", "θ − θ_r", "errors",
    EPos => "e_pos", "m", "distance between p and p_r", "errors",
    V => "v", "m/s", "forward body velocity of the reference point", "velocity",
    VLat => "v_lat", "m/s", "lateral body velocity, the skid (D7)", "velocity",
    Omega => "omega", "rad/s", "yaw rate", "velocity",
    XIcr => "x_icr", "m", "ICR in the body frame (B2), where |ω| ≥ 0.05 rad/s", "icr",
    YIcr => "y_icr", "m", "ICR in the body frame (B2)", "icr",
    TauRight => "tau_right", "N m", "applied (saturated) torque, right wheel or side", "torque",
    TauLeft => "tau_left", "N m", "applied (saturated) torque, left wheel or side", "torque",
    Saturated => "saturated", "", "1 where the torque limit or the motor envelope (H1) cut the command", "torque",
    VCmd => "v_cmd", "m/s", "velocity command z_c (A29) or the kinematic law's output", "command",
    OmegaCmd => "omega_cmd", "rad/s", "yaw-rate command", "command",
    FV => "f_v", "m/s²", "true lumped disturbance (A14), (D8)", "disturbance",
    FOmega => "f_omega", "rad/s²", "true lumped disturbance (A14), (D8)", "disturbance",
    FVHat => "f_v_hat", "m/s²", "the GESO's estimate (A33)", "disturbance",
    FOmegaHat => "f_omega_hat", "rad/s²", "the GESO's estimate (A33)", "disturbance",
    Slip1 => "slip_1", "rad/s", "wheel slip ζ_1 (D7)", "wheels",
    Slip2 => "slip_2", "rad/s", "wheel slip ζ_2 (D7)", "wheels",
    Slip3 => "slip_3", "rad/s", "wheel slip ζ_3 (D7)", "wheels",
    Slip4 => "slip_4", "rad/s", "wheel slip ζ_4 (D7)", "wheels",
    WheelRate1 => "wheel_rate_1", "rad/s", "true spin rate of wheel 1", "wheels",
    WheelRate2 => "wheel_rate_2", "rad/s", "true spin rate of wheel 2", "wheels",
    WheelRate3 => "wheel_rate_3", "rad/s", "true spin rate of wheel 3", "wheels",
    WheelRate4 => "wheel_rate_4", "rad/s", "true spin rate of wheel 4", "wheels",
    Mu1 => "mu_1", "", "friction coefficient under wheel 1 (D2)", "wheels",
    Mu2 => "mu_2", "", "friction coefficient under wheel 2 (D2)", "wheels",
    Mu3 => "mu_3", "", "friction coefficient under wheel 3 (D2)", "wheels",
    Mu4 => "mu_4", "", "friction coefficient under wheel 4 (D2)", "wheels",
    XMeas => "x_meas", "m", "the pose the controller saw (H8), (H9)", "sensors",
    YMeas => "y_meas", "m", "the pose the controller saw", "sensors",
    ThetaMeas => "theta_meas", "rad", "the heading the controller saw", "sensors",
    VMeas => "v_meas", "m/s", "the forward velocity the controller saw (H10)", "sensors",
    OmegaMeas => "omega_meas", "rad/s", "the yaw rate the controller saw (H10)", "sensors",
    VSlip => "v_slip", "m/s", "v_meas − v: the longitudinal slip the encoders see, d1 of (I1)", "sensors",
    D1Hat => "d1_hat", "m/s", "the kinematic ESO's estimate of d1 (I2)", "kinematic",
    D2Hat => "d2_hat", "m/s", "the kinematic ESO's estimate of d2 = −v_lat (I2)", "kinematic",
    D3Hat => "d3_hat", "rad/s", "the kinematic ESO's estimate of the yaw slip d3 (I2)", "kinematic",
    TractionFlag => "traction_flag", "", "1 while the traction rule sees a wheel slide (I6)", "traction",
    GammaUsed => "gamma_used", "m/s²", "|v_x ω| after velocity scaling (B35)", "scaling",
    SlipRatio1 => "slip_ratio_1", "", "slip ratio κ_1 = −σ_x (K2), (K8): + while driving, − while braking", "slip",
    SlipRatio2 => "slip_ratio_2", "", "slip ratio κ_2 (K8)", "slip",
    SlipRatio3 => "slip_ratio_3", "", "slip ratio κ_3 (K8)", "slip",
    SlipRatio4 => "slip_ratio_4", "", "slip ratio κ_4 (K8)", "slip",
    TanAlpha1 => "tan_alpha_1", "", "tangent of the slip angle, σ_y of wheel 1 (K2), (K8)", "slip",
    TanAlpha2 => "tan_alpha_2", "", "tan α_2 (K8)", "slip",
    TanAlpha3 => "tan_alpha_3", "", "tan α_3 (K8)", "slip",
    TanAlpha4 => "tan_alpha_4", "", "tan α_4 (K8)", "slip",
    MuCap1 => "mu_cap_1", "", "the coefficient wheel 1's law worked under, μ_c (N5): mu_1 except past a peak", "wheels",
    MuCap2 => "mu_cap_2", "", "μ_c of wheel 2 (N5)", "wheels",
    MuCap3 => "mu_cap_3", "", "μ_c of wheel 3 (N5)", "wheels",
    MuCap4 => "mu_cap_4", "", "μ_c of wheel 4 (N5)", "wheels",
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
    /// The torque limit or the motor envelope cut the command (H1).
    pub torque_limited: Option<bool>,
    /// Velocity command [v, ω].
    pub velocity_command: Option<[f64; 2]>,
    /// True lumped disturbance f (A14), (D8).
    pub disturbance: Option<[f64; 2]>,
    /// The GESO's estimate f̂.
    pub disturbance_estimate: Option<[f64; 2]>,
    /// Wheel slips (D7) [rad/s].
    pub slips: [Option<f64>; 4],
    /// True wheel spin rates [rad/s].
    pub wheel_rates: [Option<f64>; 4],
    /// Friction coefficient under each wheel (D2).
    pub mu: [Option<f64>; 4],
    /// The pose the controller saw at its last sample [m, m, rad].
    pub measured_pose: [f64; 3],
    /// The velocities [v, ω] the controller saw at its last sample [m/s, rad/s].
    pub measured_velocity: [f64; 2],
    /// The kinematic ESO's estimates d̂1, d̂2, d̂3 (I2).
    pub kinematic_estimate: Option<[f64; 3]>,
    /// The traction rule's flag (I6).
    pub traction_flag: Option<bool>,
    /// |v_x ω| after velocity scaling (B35) [m/s²].
    pub gamma_used: Option<f64>,
    /// Slip ratio κ_i = −σ_x,i of each wheel (K2), (K8).
    pub slip_ratio: [Option<f64>; 4],
    /// tan α_i = σ_y,i of each wheel (K2), (K8).
    pub tan_alpha: [Option<f64>; 4],
    /// The coefficient μ_c,i each wheel's law worked under in the step (N5).
    pub mu_cap: [Option<f64>; 4],
}

/// Yaw rates below this leave the ICR undefined in the telemetry [rad/s] (docs/model.md F).
pub const ICR_MIN_YAW_RATE: f64 = 0.05;

fn pair(p: Option<[f64; 2]>) -> [Option<f64>; 2] {
    p.map_or([None, None], |[a, b]| [Some(a), Some(b)])
}

impl Row {
    /// The cells in [`COLUMNS`] order.
    pub fn cells(&self) -> [Option<f64>; COLUMNS.len()] {
        let [x_icr, y_icr] = pair(self.icr);
        let [tau_r, tau_l] = pair(self.torque);
        let [v_cmd, w_cmd] = pair(self.velocity_command);
        let [f_v, f_w] = pair(self.disturbance);
        let [fh_v, fh_w] = pair(self.disturbance_estimate);
        let [p0, p1, p2] = self.pose.map(Some);
        let [r0, r1, r2] = self.reference.map(Some);
        let [e0, e1, e2] = self.error.map(Some);
        let [s1, s2, s3, s4] = self.slips;
        let [w1, w2, w3, w4] = self.wheel_rates;
        let [mu1, mu2, mu3, mu4] = self.mu;
        let [xm, ym, thm] = self.measured_pose.map(Some);
        let [vm, wm] = self.measured_velocity.map(Some);
        let [d1, d2, d3] = self.kinematic_estimate.map_or([None; 3], |d| d.map(Some));
        let [k1, k2, k3, k4] = self.slip_ratio;
        let [a1, a2, a3, a4] = self.tan_alpha;
        let [c1, c2, c3, c4] = self.mu_cap;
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
            self.torque_limited.map(f64::from),
            v_cmd,
            w_cmd,
            f_v,
            f_w,
            fh_v,
            fh_w,
            s1,
            s2,
            s3,
            s4,
            w1,
            w2,
            w3,
            w4,
            mu1,
            mu2,
            mu3,
            mu4,
            xm,
            ym,
            thm,
            vm,
            wm,
            Some(self.measured_velocity[0] - self.v),
            d1,
            d2,
            d3,
            self.traction_flag.map(f64::from),
            self.gamma_used,
            k1,
            k2,
            k3,
            k4,
            a1,
            a2,
            a3,
            a4,
            c1,
            c2,
            c3,
            c4,
        ]
    }

    /// The row whose [`Row::cells`] are `cells` (its inverse).
    pub fn from_cells(c: [Option<f64>; COLUMNS.len()]) -> Self {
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
            torque_limited: c[18].map(|flag| flag != 0.0),
            velocity_command: pair(19),
            disturbance: pair(21),
            disturbance_estimate: pair(23),
            slips: [c[25], c[26], c[27], c[28]],
            wheel_rates: [c[29], c[30], c[31], c[32]],
            mu: [c[33], c[34], c[35], c[36]],
            measured_pose: [value(37), value(38), value(39)],
            measured_velocity: [value(40), value(41)],
            kinematic_estimate: match (c[43], c[44], c[45]) {
                (Some(a), Some(b), Some(d)) => Some([a, b, d]),
                _ => None,
            },
            traction_flag: c[46].map(|flag| flag != 0.0),
            gamma_used: c[47],
            slip_ratio: [c[48], c[49], c[50], c[51]],
            tan_alpha: [c[52], c[53], c[54], c[55]],
            mu_cap: [c[56], c[57], c[58], c[59]],
        }
    }

    /// The ICR (B2) of body velocities (v_x, v_y, ω), or `None` while |ω| < 0.05 rad/s.
    pub fn icr_of(v_x: f64, v_y: f64, omega: f64) -> Option<[f64; 2]> {
        (omega.abs() >= ICR_MIN_YAW_RATE).then(|| [-v_y / omega, v_x / omega])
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
             tau_right,tau_left,saturated,v_cmd,omega_cmd,f_v,f_omega,f_v_hat,f_omega_hat,\
             slip_1,slip_2,slip_3,slip_4,wheel_rate_1,wheel_rate_2,wheel_rate_3,wheel_rate_4,\
             mu_1,mu_2,mu_3,mu_4,x_meas,y_meas,theta_meas,v_meas,omega_meas,v_slip,\
             d1_hat,d2_hat,d3_hat,traction_flag,gamma_used,\
             slip_ratio_1,slip_ratio_2,slip_ratio_3,slip_ratio_4,\
             tan_alpha_1,tan_alpha_2,tan_alpha_3,tan_alpha_4,\
             mu_cap_1,mu_cap_2,mu_cap_3,mu_cap_4"
        );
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
