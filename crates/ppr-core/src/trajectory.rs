//! The sampled output of one simulation run.

/// One value per sample `k = 0..=N` at `t = k T`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// `t = k T`, s.
    pub time: Vec<f64>,
    /// `r(k)`, mm.
    pub reference: Vec<f64>,
    /// True table position `y = G_r theta` at `t`, mm.
    pub position: Vec<f64>,
    /// The sensor's reading of `y`, mm (what the controller sees).
    pub measured: Vec<f64>,
    /// `u(k)`, the controller's output, V (the plant sees it clipped to the voltage limit,
    /// one sample later with a computation delay).
    pub control: Vec<f64>,
    /// The controller's region (0-3 for PPR and the pulse compensators, -1 otherwise).
    pub region: Vec<i8>,
    /// First difference of the measurement, Eq. (6), mm/s.
    pub velocity_estimate: Vec<f64>,
    /// Armature current, A.
    pub current: Vec<f64>,
    /// Motor speed, rad/s.
    pub speed: Vec<f64>,
    /// Friction torque `T_f`, N m.
    pub friction_torque: Vec<f64>,
    /// Sub-steps the integrator had to split because the fixed step could not follow the
    /// dynamics ([`crate::stepping::refined_step`]); 0 means plain fixed-step ROS2 throughout.
    pub refinements: u64,
    /// Samples where the exact stepper hit its cap of mode switches
    /// ([`crate::stepping::exact::MAX_SWITCHES`]) and finished the sample without event detection
    /// ([`crate::stepping::exact::ExactStepper::capped_samples`]); always 0 for the fixed step.
    pub capped_samples: u64,
    /// Steps the adaptive stepper accepted over the run ([`crate::stepping::adaptive`]; the
    /// rejected ones are `refinements`); 0 for the other steppers.
    pub steps: u64,
}

impl Trajectory {
    /// An empty trajectory with room for `samples` samples.
    pub fn with_capacity(samples: usize) -> Self {
        Trajectory {
            time: Vec::with_capacity(samples),
            reference: Vec::with_capacity(samples),
            position: Vec::with_capacity(samples),
            measured: Vec::with_capacity(samples),
            control: Vec::with_capacity(samples),
            region: Vec::with_capacity(samples),
            velocity_estimate: Vec::with_capacity(samples),
            current: Vec::with_capacity(samples),
            speed: Vec::with_capacity(samples),
            friction_torque: Vec::with_capacity(samples),
            refinements: 0,
            capped_samples: 0,
            steps: 0,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// [`crate::metrics::step_metrics`] of this run: settled within `tolerance` (mm), stuck
    /// periods within `stuck_band`.
    pub fn step_metrics(
        &self,
        tolerance: f64,
        stuck_band: crate::metrics::StuckBand,
    ) -> crate::Result<crate::StepMetrics> {
        crate::metrics::step_metrics(
            &self.time,
            &self.reference,
            &self.position,
            &self.measured,
            &self.region,
            tolerance,
            stuck_band,
        )
    }
}
