//! Services a node offers beside its parameter services: `std_srvs/srv/Trigger` (what `ros2 service call
//! /arm1/arm/tare std_srvs/srv/Trigger` sends). The handler runs on the container's pump thread, never on a
//! node's control path: it should only hand the request over (an atomic, a channel) and answer.

use serde::{Deserialize, Serialize};

use crate::errors::RuntimeError;
use crate::node::NodeHandle;
use crate::param_services::{server_of, ServiceItem};

/// `std_srvs/srv/Trigger` request: no fields (rosidl gives an empty structure one `uint8`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TriggerRequest {
    pub structure_needs_at_least_one_member: u8,
}
impl ros2_client::Message for TriggerRequest {}

/// `std_srvs/srv/Trigger` response.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TriggerResponse {
    /// Whether the request was taken.
    pub success: bool,
    /// What happens now, or why not.
    pub message: String,
}
impl ros2_client::Message for TriggerResponse {}

impl NodeHandle {
    /// Serves `std_srvs/srv/Trigger` at `~/name` (`{node}/{name}`): `handler` answers each call (on the pump
    /// thread) with success and a message.
    pub fn trigger_service(
        &self,
        name: &'static str,
        mut handler: impl FnMut() -> (bool, String) + Send + 'static,
    ) -> Result<(), RuntimeError> {
        let server = {
            let mut rn = self.ros_node();
            server_of::<TriggerRequest, TriggerResponse>(
                &mut rn,
                self.fully_qualified_name(),
                name,
                "std_srvs",
                "Trigger",
            )?
        };
        self.pump().add(Box::new(ServiceItem {
            server,
            handler: move |_: TriggerRequest| {
                let (success, message) = handler();
                TriggerResponse { success, message }
            },
            name,
        }))?;
        Ok(())
    }
}
