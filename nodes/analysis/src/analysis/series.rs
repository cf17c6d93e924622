//! The time series of one run that the plots draw ([`RunSeries`]), seconds from t_s.

use nalgebra::{Vector3, Vector6};

/// Time series of one arm for the plots.
#[derive(Debug, Clone, Default)]
pub struct ArmSeries {
    pub name: String,
    pub arm_id: u32,
    /// Seconds from t_s (all analysed steps, not only the window).
    pub t: Vec<f64>,
    pub internal_raw: Vec<Vector6<f64>>,
    pub internal: Vec<Vector6<f64>>,
    /// External part (26), before and after smoothing.
    pub external_raw: Vec<Vector6<f64>>,
    pub external: Vec<Vector6<f64>>,
    /// World positions: commanded x_i,d (9), reference x_i,r, actual x_i, ideal x*_i,d.
    pub commanded: Vec<(f64, Vector3<f64>)>,
    pub reference: Vec<(f64, Vector3<f64>)>,
    pub actual: Vec<(f64, Vector3<f64>)>,
    pub ideal: Vec<(f64, Vector3<f64>)>,
    /// Delta x_i of (9): commanded minus ideal, both integrated from the desired twist.
    pub drift: Vec<(f64, Vector3<f64>)>,
}

/// (t, x, y, yaw) of a platform.
pub type PlatformSample = (f64, f64, f64, f64);

/// Everything the plots need.
#[derive(Debug, Clone, Default)]
pub struct RunSeries {
    pub run_name: String,
    pub arms: Vec<ArmSeries>,
    /// (t, position) of the desired and actual object.
    pub object_desired: Vec<(f64, Vector3<f64>)>,
    pub object_actual: Vec<(f64, Vector3<f64>)>,
    pub tracking_error: Vec<(f64, f64)>,
    /// (t, x, y, yaw) per platform.
    pub platforms: Vec<(String, Vec<PlatformSample>)>,
    pub window: (f64, f64),
}
