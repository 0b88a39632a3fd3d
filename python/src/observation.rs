//! What a Python controller sees at a control sample: a ``quadviz.Observation``.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use quadviz_core::channel::Channel;
use quadviz_core::control::Observation as CoreObservation;

/// What a Python controller sees at one control sample (``obs`` in ``command(self, obs)``): the
/// time, the state as the sensors give it, the references and bounds, and the controller's model
/// of the vehicle, named as the scenario file's ``[vehicle]`` names them.
///
/// Attributes
/// ----------
/// time : float
///     s (``t`` for short).
/// state : numpy.ndarray
///     (12,): φ, φ̇, θ, θ̇, ψ, ψ̇ (rad, rad/s), z, ż (m, m/s, z down), x, ẋ, y, ẏ.
/// reference : numpy.ndarray
///     (4, 3): y_d, ẏ_d, ÿ_d for roll, pitch, yaw, altitude.
/// lower, upper : numpy.ndarray
///     (4,): each channel's bounds y_lo, y_hi now.
/// mass : float
///     kg.
/// gravity : float
///     m/s² (``g`` for short).
/// arm_length : float
///     m (``arm``).
/// ix, iy, iz : float
///     kg·m².
/// rotor_inertia : float
///     kg·m² (``jr``).
/// thrust_coefficient : float
///     N·s² (``b``): a rotor's thrust is bΩ².
/// drag_coefficient : float
///     N·m·s² (``d``): a rotor's yaw torque is dΩ².
#[pyclass(frozen, name = "Observation", module = "quadviz")]
pub struct Observation {
    #[pyo3(get, name = "time")]
    t: f64,
    state: [f64; 12],
    /// Per channel: y_d, ẏ_d, ÿ_d.
    reference: [f64; 12],
    lower: [f64; 4],
    upper: [f64; 4],
    #[pyo3(get)]
    mass: f64,
    #[pyo3(get, name = "gravity")]
    g: f64,
    #[pyo3(get, name = "arm_length")]
    arm: f64,
    #[pyo3(get)]
    ix: f64,
    #[pyo3(get)]
    iy: f64,
    #[pyo3(get)]
    iz: f64,
    #[pyo3(get, name = "rotor_inertia")]
    jr: f64,
    #[pyo3(get, name = "thrust_coefficient")]
    b: f64,
    #[pyo3(get, name = "drag_coefficient")]
    d: f64,
}

impl Observation {
    pub fn new(o: &CoreObservation) -> Self {
        let mut reference = [0.0; 12];
        for (k, channel) in Channel::ALL.into_iter().enumerate() {
            let r = &o.references[channel];
            reference[3 * k..3 * k + 3].copy_from_slice(&[r.value, r.rate, r.acceleration]);
        }
        let m = o.model;
        Self {
            t: o.time,
            state: o.state.to_array(),
            reference,
            lower: Channel::ALL.map(|c| o.corridors[c].lower),
            upper: Channel::ALL.map(|c| o.corridors[c].upper),
            mass: m.mass,
            g: m.gravity,
            arm: m.arm_length,
            ix: m.ix,
            iy: m.iy,
            iz: m.iz,
            jr: m.rotor_inertia,
            b: m.thrust_coefficient,
            d: m.drag_coefficient,
        }
    }
}

#[pymethods]
impl Observation {
    /// The state as the sensors give it, (12,): φ, φ̇, θ, θ̇, ψ, ψ̇, z, ż, x, ẋ, y, ẏ.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.state)
    }

    /// (4, 3): y_d, ẏ_d, ÿ_d for roll, pitch, yaw, altitude.
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyArray1::from_slice(py, &self.reference).reshape([4, 3])?.into_any())
    }

    /// (4,): each channel's lower bound y_lo now.
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.lower)
    }

    /// (4,): each channel's upper bound y_hi now.
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.upper)
    }

    /// ``time``, short.
    #[getter(t)]
    fn short_t(&self) -> f64 {
        self.t
    }

    /// ``gravity``, short.
    #[getter(g)]
    fn short_g(&self) -> f64 {
        self.g
    }

    /// ``arm_length``, short.
    #[getter(arm)]
    fn short_arm(&self) -> f64 {
        self.arm
    }

    /// ``rotor_inertia``, short.
    #[getter(jr)]
    fn short_jr(&self) -> f64 {
        self.jr
    }

    /// ``thrust_coefficient``, short.
    #[getter(b)]
    fn short_b(&self) -> f64 {
        self.b
    }

    /// ``drag_coefficient``, short.
    #[getter(d)]
    fn short_d(&self) -> f64 {
        self.d
    }

    fn __repr__(&self) -> String {
        format!("Observation(time={})", self.t)
    }
}
