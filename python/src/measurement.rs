//! What a Python controller reads: the [`Measurement`] the robot's sensors built (docs/model.md
//! H) and the reference sample. Truth never goes in here.

use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use skidpad::control;

/// What the robot's sensors give at one control sample (docs/model.md H): the pose fix, the
/// encoder and gyro velocities, the encoder wheel rates and, where torques drive the plant,
/// the torques the motors applied over the last period. Nothing else of the plant.
#[pyclass(module = "skidpad", frozen)]
#[derive(Clone)]
pub struct Measurement {
    pub inner: control::Measurement,
}

/// What `__reduce__` answers for a class that its constructor rebuilds from `args`.
fn rebuilt_by_calling<'py, T, A>(
    slf: &Bound<'py, T>,
    args: A,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)>
where
    T: pyo3::PyClass,
    A: IntoPyObject<'py>,
    PyErr: From<A::Error>,
{
    use pyo3::BoundObject;
    let args = args.into_pyobject(slf.py())?.into_any().into_bound();
    Ok((slf.as_any().get_type().into_any(), args))
}

/// The names of [`Measurement::array`]'s entries, in order.
pub const MEASUREMENT_FIELDS: [&str; 10] = [
    "t",
    "x",
    "y",
    "theta",
    "v",
    "omega",
    "wheel_rate_a",
    "wheel_rate_b",
    "applied_torque_right",
    "applied_torque_left",
];

impl Measurement {
    /// The entries of `array()`.
    pub fn values(m: &control::Measurement) -> [f64; 10] {
        let [tr, tl] = m.applied_torque.unwrap_or([f64::NAN; 2]);
        [
            m.t,
            m.pose[0],
            m.pose[1],
            m.pose[2],
            m.v,
            m.omega,
            m.wheel_rates[0],
            m.wheel_rates[1],
            tr,
            tl,
        ]
    }
}

#[pymethods]
impl Measurement {
    /// A measurement of one's own, for testing a controller away from the plant:
    /// `Measurement(t, pose, v, omega, wheel_rates=(0, 0), applied_torque=None)`, in the units
    /// of its fields.
    #[new]
    #[pyo3(signature = (t, pose, v, omega, wheel_rates=(0.0, 0.0), applied_torque=None))]
    fn new(
        t: f64,
        pose: (f64, f64, f64),
        v: f64,
        omega: f64,
        wheel_rates: (f64, f64),
        applied_torque: Option<(f64, f64)>,
    ) -> Self {
        Self {
            inner: control::Measurement {
                t,
                pose: pose.into(),
                v,
                omega,
                wheel_rates: wheel_rates.into(),
                applied_torque: applied_torque.map(Into::into),
            },
        }
    }

    /// Pickles and copies as its fields: `pickle`, `copy.deepcopy` and process pools.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let m = &slf.get().inner;
        let args = (
            m.t,
            (m.pose[0], m.pose[1], m.pose[2]),
            m.v,
            m.omega,
            (m.wheel_rates[0], m.wheel_rates[1]),
            m.applied_torque.map(|[r, l]| (r, l)),
        );
        rebuilt_by_calling(slf, args)
    }

    /// Equal when every field is (bit for bit: NaN is not equal to itself).
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Self>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    /// Time of the sample [s].
    #[getter]
    fn t(&self) -> f64 {
        self.inner.t
    }

    /// Measured pose (x [m], y [m], θ [rad]); θ is not wrapped.
    #[getter]
    fn pose(&self) -> (f64, f64, f64) {
        let [x, y, theta] = self.inner.pose;
        (x, y, theta)
    }

    /// Measured forward velocity [m/s] (from the encoders).
    #[getter]
    fn v(&self) -> f64 {
        self.inner.v
    }

    /// Measured yaw rate [rad/s] (the gyro).
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.omega
    }

    /// Encoder wheel rates [rad/s]: diff drive (right, left); skid steer (left, right); zeros on
    /// the ideal skid-steer plant, which has no wheel spins.
    #[getter]
    fn wheel_rates(&self) -> (f64, f64) {
        let [a, b] = self.inner.wheel_rates;
        (a, b)
    }

    /// The torques the motors applied over the last control period, after the torque limit
    /// and the motor envelope [N m] (right, left); `None` before the first period and where
    /// velocities drive the plant.
    #[getter]
    fn applied_torque(&self) -> Option<(f64, f64)> {
        self.inner.applied_torque.map(|[r, l]| (r, l))
    }

    /// The measurement as a float64 array: t, x, y, θ, v, ω, the two wheel rates and the two
    /// applied torques (NaN where there are none); `skidpad.MEASUREMENT_FIELDS` names them.
    fn array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Self::values(&self.inner).to_vec().into_pyarray(py)
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        format!(
            "Measurement(t={} s, pose=({:.4} m, {:.4} m, {:.4} rad), v={:.4} m/s, omega={:.4} rad/s)",
            m.t, m.pose[0], m.pose[1], m.pose[2], m.v, m.omega
        )
    }
}

/// The reference at one control sample: the pose to track (or the target) and its velocity
/// profile.
#[pyclass(module = "skidpad", frozen)]
#[derive(Clone)]
pub struct ReferenceSample {
    /// Time [s].
    pub t: f64,
    pub inner: control::ReferenceSample,
}

impl ReferenceSample {
    /// The entries of `array()`.
    pub fn values(t: f64, r: &control::ReferenceSample) -> [f64; 8] {
        [
            t,
            r.pose[0],
            r.pose[1],
            r.pose[2],
            r.v,
            r.omega,
            r.v_dot,
            r.omega_dot,
        ]
    }
}

/// The names of [`ReferenceSample::array`]'s entries, in order.
pub const REFERENCE_FIELDS: [&str; 8] = [
    "t",
    "x_r",
    "y_r",
    "theta_r",
    "v_r",
    "omega_r",
    "v_r_dot",
    "omega_r_dot",
];

#[pymethods]
impl ReferenceSample {
    /// A reference sample of one's own, for testing a controller away from the plant:
    /// `ReferenceSample(t, pose, v, omega, v_dot=0, omega_dot=0)`, in the units of its fields.
    #[new]
    #[pyo3(signature = (t, pose, v, omega, v_dot=0.0, omega_dot=0.0))]
    fn new(t: f64, pose: (f64, f64, f64), v: f64, omega: f64, v_dot: f64, omega_dot: f64) -> Self {
        Self {
            t,
            inner: control::ReferenceSample {
                pose: pose.into(),
                v,
                omega,
                v_dot,
                omega_dot,
            },
        }
    }

    /// Pickles and copies as its fields.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let (t, r) = (slf.get().t, &slf.get().inner);
        let args = (
            t,
            (r.pose[0], r.pose[1], r.pose[2]),
            r.v,
            r.omega,
            r.v_dot,
            r.omega_dot,
        );
        rebuilt_by_calling(slf, args)
    }

    /// Equal when every field is.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Self>()
            .is_ok_and(|o| o.get().t == self.t && o.get().inner == self.inner)
    }

    /// Time [s].
    #[getter]
    fn t(&self) -> f64 {
        self.t
    }

    /// Reference pose (x_r [m], y_r [m], θ_r [rad]); for regulation, the target.
    #[getter]
    fn pose(&self) -> (f64, f64, f64) {
        let [x, y, theta] = self.inner.pose;
        (x, y, theta)
    }

    /// Reference speed v_r [m/s].
    #[getter]
    fn v(&self) -> f64 {
        self.inner.v
    }

    /// Reference yaw rate ω_r [rad/s].
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.omega
    }

    /// dv_r/dt [m/s²].
    #[getter]
    fn v_dot(&self) -> f64 {
        self.inner.v_dot
    }

    /// dω_r/dt [rad/s²].
    #[getter]
    fn omega_dot(&self) -> f64 {
        self.inner.omega_dot
    }

    /// t, x_r, y_r, θ_r, v_r, ω_r, v̇_r, ω̇_r as a float64 array.
    fn array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Self::values(self.t, &self.inner).to_vec().into_pyarray(py)
    }

    fn __repr__(&self) -> String {
        let r = &self.inner;
        format!(
            "ReferenceSample(t={} s, pose=({:.4} m, {:.4} m, {:.4} rad), v={:.4} m/s, omega={:.4} rad/s)",
            self.t, r.pose[0], r.pose[1], r.pose[2], r.v, r.omega
        )
    }
}
