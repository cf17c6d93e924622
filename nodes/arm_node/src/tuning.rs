//! Live parameter changes: a thread of its own ([`spawn`]) validates each accepted change
//! (`crate::params::validate`) and hands the prepared [`Tunables`] to the control loop, which applies
//! them from its next step ([`apply`]: field copies only, nothing allocates on the control thread).

use std::sync::Arc;

use coop_control::arm_step::ArmParams;
use coop_runtime::params::ParamStore;
use coop_runtime::{log_info, select, NodeHandle, Receiver};
use crossbeam_channel::{bounded, Sender};
use nalgebra::Vector6;

use crate::kinematics::ARM_DOF;
use crate::options_runtime::OptionsRuntime;
use crate::params::{validate, Params, Tunables};
use crate::NodeError;

/// Starts the parameter thread (`arm_tuner`); the loop takes the new tunables from the receiver (at most
/// one waiting set: a newer one replaces it).
pub fn spawn(node: &NodeHandle) -> Result<Receiver<Tunables>, NodeError> {
    let store = Arc::clone(node.params());
    let (tx, rx) = bounded::<Tunables>(1);
    let (rx2, n2) = (rx.clone(), node.clone());
    std::thread::Builder::new()
        .name("arm_tuner".into())
        .spawn(move || tuner(store, tx, rx2, n2))
        .map_err(|source| NodeError::Io {
            what: "cannot start the parameter thread".into(),
            source,
        })?;
    Ok(rx)
}

fn tuner(
    store: Arc<ParamStore>,
    tx: Sender<Tunables>,
    rx_own: Receiver<Tunables>,
    node: NodeHandle,
) {
    let changes = store.subscribe();
    let stop = node.shutdown().clone();
    loop {
        select! {
            recv(stop.receiver()) -> _ => return,
            recv(changes) -> c => {
                if c.is_err() { return; }
                while changes.try_recv().is_ok() {}
                match Params::from_store(&store).map_err(|e| e.to_string()).and_then(|p| validate(&p)) {
                    Ok(t) => {
                        log_info!(
                            node.logger(),
                            "new gains applied from the next step: K {:?}, D {:?}, M {:?}, ik.gain {}",
                            t.impedance.gains.k.diagonal().as_slice(),
                            t.impedance.gains.d.diagonal().as_slice(),
                            t.impedance.gains.m.diagonal().as_slice(),
                            t.ik_gain
                        );
                        let _ = rx_own.try_recv(); // replace a not yet applied set
                        let _ = tx.try_send(t);
                        node.notify().notify(); // the loop applies them on its next turn
                    }
                    Err(e) => coop_runtime::log_error!(node.logger(), "accepted parameters do not validate: {e}"),
                }
            }
        }
    }
}

/// Applies new tunables to the arm's parameters, the options' object mass and the stale timeout.
pub fn apply(
    t: Tunables,
    p: &mut ArmParams<ARM_DOF>,
    opts: &mut OptionsRuntime,
    stale_timeout: &mut f64,
) {
    if !opts.estimating() {
        p.grasp = t.grasp; // with grasp estimation the estimate stays (options.rs)
    }
    p.n_arms = t.n_arms;
    p.object_mass = opts.options.compensation_mass(t.object_mass);
    opts.object_mass = t.object_mass;
    p.gravity_compensation = t.gravity_compensation;
    p.impedance = t.impedance;
    p.tool_mass = t.tool_mass;
    p.tool_com = t.tool_com;
    p.clik.kp = Vector6::repeat(t.ik_gain);
    p.clik.damping_max = t.ik_damping_max;
    p.clik.sigma_threshold = t.ik_sigma_threshold;
    p.clik.k_joint_limit = t.ik_nullspace_gain;
    *stale_timeout = t.stale_timeout; // field copies only: nothing allocates here
}
