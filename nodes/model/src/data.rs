//! Preallocated workspace of the algorithms (one per model and thread).

use crate::model::Model;
use crate::spatial::{Force, Inertia, Motion, Se3};
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

/// Workspace for every algorithm; sized once by [`Data::new`], never reallocated.
#[derive(Clone, Debug)]
pub struct Data {
    /// `parent_M_i`, placement of body i in its parent body.
    pub li_m_i: Vec<Se3>,
    /// `world_M_i`, placement of body i in the base frame.
    pub o_m_i: Vec<Se3>,
    /// Body twists in body frames.
    pub v: Vec<Motion>,
    /// Body spatial accelerations in body frames (gravity included as a base acceleration).
    pub a: Vec<Motion>,
    /// Body forces in body frames (RNEA), transmitted through each joint after the backward pass.
    pub f: Vec<Force>,
    /// Joint motion subspaces in the base frame (CRBA).
    pub o_s: Vec<Motion>,
    /// Composite rigid-body inertias in the base frame (CRBA).
    pub o_ycrb: Vec<Inertia>,
    /// Articulated-body inertias (ABA).
    pub ia: Vec<Matrix6<f64>>,
    /// Articulated bias forces (ABA).
    pub pa: Vec<Vector6<f64>>,
    /// `U_i = IA_i S_i` (ABA).
    pub u: Vec<Vector6<f64>>,
    /// `D_i = S_i^T U_i` (ABA).
    pub d: Vec<f64>,
    /// `u_i = tau_i - S_i^T pA_i` (ABA).
    pub uu: Vec<f64>,
    /// Velocity-product accelerations `c_i = v_i x S_i qd_i` (ABA).
    pub c: Vec<Motion>,
    /// Joint torques (RNEA, gravity, nonlinear effects).
    pub tau: DVector<f64>,
    /// Joint accelerations (ABA).
    pub ddq: DVector<f64>,
    /// Joint-space mass matrix (CRBA), full and symmetric.
    pub m: DMatrix<f64>,
}

impl Data {
    /// Workspace for `model`.
    pub fn new(model: &Model) -> Data {
        let n = model.nv();
        Data {
            li_m_i: vec![Se3::identity(); n],
            o_m_i: vec![Se3::identity(); n],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            o_s: vec![Motion::zero(); n],
            o_ycrb: vec![Inertia::zero(); n],
            ia: vec![Matrix6::zeros(); n],
            pa: vec![Vector6::zeros(); n],
            u: vec![Vector6::zeros(); n],
            d: vec![0.0; n],
            uu: vec![0.0; n],
            c: vec![Motion::zero(); n],
            tau: DVector::zeros(n),
            ddq: DVector::zeros(n),
            m: DMatrix::zeros(n, n),
        }
    }
}
