//! The six rcl_interfaces parameter services of a node, served from its [`ParamStore`]
//! (what `ros2 param list/get/set/describe/dump` and rclpy's parameter client call).
//! ros2-client's built-in services describe every parameter as "(description missing)"
//! without ranges or read-only flags, so the runtime serves its own.

use std::sync::Arc;

use ros2_client::dds::rustdds::mio1::event::Source;
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces as rcl;
use ros2_client::service::{Server, ServiceMapping};
use ros2_client::{Message as RcMessage, Name, ServiceTypeName};

use crate::errors::RuntimeError;
use crate::params::{NumericRange, ParamDescriptor, ParamStore, ParamValue};
use crate::pump::{Pump, PumpItem};

pub(crate) struct ServiceItem<Req: RcMessage, Resp: RcMessage, F> {
    pub(crate) server: Server<Req, Resp>,
    pub(crate) handler: F,
    pub(crate) name: &'static str,
}

impl<Req, Resp, F> PumpItem for ServiceItem<Req, Resp, F>
where
    Req: RcMessage + Clone + Send + 'static,
    Resp: RcMessage + Send + 'static,
    F: FnMut(Req) -> Resp + Send,
{
    fn source(&mut self) -> &mut dyn Source {
        &mut self.server
    }
    fn on_ready(&mut self) -> bool {
        let mut errors = 0;
        loop {
            match self.server.receive_request() {
                Ok(Some((id, req))) => {
                    let resp = (self.handler)(req);
                    if let Err(e) = self.server.send_response(id, resp) {
                        eprintln!("coop_runtime: {} response failed: {e:?}", self.name);
                    }
                }
                Ok(None) => return true,
                Err(e) => {
                    eprintln!("coop_runtime: {} bad request: {e:?}", self.name);
                    errors += 1;
                    if errors > 64 {
                        return true;
                    }
                }
            }
        }
    }
}

fn descriptor_to_raw(d: ParamDescriptor) -> raw::ParameterDescriptor {
    let (floating_point_range, integer_range) = match d.range {
        NumericRange::None => (vec![], vec![]),
        NumericRange::Float { from, to, step } => (
            vec![raw::FloatingPointRange {
                from_value: from,
                to_value: to,
                step,
            }],
            vec![],
        ),
        NumericRange::Integer { from, to, step } => (
            vec![],
            vec![raw::IntegerRange {
                from_value: from,
                to_value: to,
                step: step as i64,
            }],
        ),
    };
    raw::ParameterDescriptor {
        name: d.name,
        r#type: d.ty as u8,
        description: d.description,
        // the accepted values of a string, as generate_parameter_library writes them there
        additional_constraints: match (d.one_of.is_empty(), d.additional_constraints.is_empty()) {
            (true, _) => d.additional_constraints,
            (false, true) => format!("one of [{}]", d.one_of.join(", ")),
            (false, false) => format!(
                "one of [{}]; {}",
                d.one_of.join(", "),
                d.additional_constraints
            ),
        },
        read_only: d.read_only,
        dynamic_typing: false,
        floating_point_range,
        integer_range,
    }
}

fn result(r: Result<(), String>) -> raw::SetParametersResult {
    match r {
        Ok(()) => raw::SetParametersResult {
            successful: true,
            reason: String::new(),
        },
        Err(reason) => raw::SetParametersResult {
            successful: false,
            reason,
        },
    }
}

fn server<Req, Resp>(
    node: &mut ros2_client::Node,
    fqn: &str,
    name: &str,
    ty: &str,
) -> Result<Server<Req, Resp>, RuntimeError>
where
    Req: RcMessage + Clone + 'static,
    Resp: RcMessage + 'static,
{
    server_of(node, fqn, name, "rcl_interfaces", ty)
}

/// A service server `{fqn}/{name}` of type `{package}/srv/{ty}` with the services' QoS (what every
/// service of the suite uses).
pub(crate) fn server_of<Req, Resp>(
    node: &mut ros2_client::Node,
    fqn: &str,
    name: &str,
    package: &str,
    ty: &str,
) -> Result<Server<Req, Resp>, RuntimeError>
where
    Req: RcMessage + Clone + 'static,
    Resp: RcMessage + 'static,
{
    let qos = crate::qos::services();
    node.create_server::<Req, Resp>(
        ServiceMapping::Enhanced,
        &Name::new(fqn, name).map_err(RuntimeError::dds)?,
        &ServiceTypeName::new(package, ty),
        qos.clone(),
        qos,
    )
    .map_err(RuntimeError::dds)
}

/// Creates the six servers on `node` and hands them to the pump.
pub(crate) fn start(
    node: &mut ros2_client::Node,
    fqn: &str,
    store: &Arc<ParamStore>,
    pump: &Pump,
) -> Result<(), RuntimeError> {
    let s = Arc::clone(store);
    pump.add(Box::new(ServiceItem {
        server: server::<rcl::ListParametersRequest, rcl::ListParametersResponse>(
            node,
            fqn,
            "list_parameters",
            "ListParameters",
        )?,
        handler: move |r: rcl::ListParametersRequest| {
            let (names, prefixes) = s.list(&r.prefixes, r.depth);
            rcl::ListParametersResponse {
                result: rcl::ListParametersResult { names, prefixes },
            }
        },
        name: "list_parameters",
    }))?;
    let s = Arc::clone(store);
    pump.add(Box::new(ServiceItem {
        server: server::<rcl::GetParametersRequest, rcl::GetParametersResponse>(
            node,
            fqn,
            "get_parameters",
            "GetParameters",
        )?,
        handler: move |r: rcl::GetParametersRequest| rcl::GetParametersResponse {
            values: s.get_many(&r.names).into_iter().map(Into::into).collect(),
        },
        name: "get_parameters",
    }))?;
    let s = Arc::clone(store);
    pump.add(Box::new(ServiceItem {
        server: server::<rcl::GetParameterTypesRequest, rcl::GetParameterTypesResponse>(
            node,
            fqn,
            "get_parameter_types",
            "GetParameterTypes",
        )?,
        handler: move |r: rcl::GetParameterTypesRequest| rcl::GetParameterTypesResponse {
            values: s.types(&r.names),
        },
        name: "get_parameter_types",
    }))?;
    let s = Arc::clone(store);
    pump.add(Box::new(ServiceItem {
        server: server::<rcl::DescribeParametersRequest, rcl::DescribeParametersResponse>(
            node,
            fqn,
            "describe_parameters",
            "DescribeParameters",
        )?,
        handler: move |r: rcl::DescribeParametersRequest| rcl::DescribeParametersResponse {
            values: s
                .describe(&r.names)
                .into_iter()
                .map(descriptor_to_raw)
                .collect(),
        },
        name: "describe_parameters",
    }))?;
    let s = Arc::clone(store);
    pump.add(Box::new(ServiceItem {
        server: server::<rcl::SetParametersRequest, rcl::SetParametersResponse>(
            node,
            fqn,
            "set_parameters",
            "SetParameters",
        )?,
        handler: move |r: rcl::SetParametersRequest| rcl::SetParametersResponse {
            results: r
                .parameter
                .into_iter()
                .map(|p| result(s.set(&p.name, ParamValue::from(p.value))))
                .collect(),
        },
        name: "set_parameters",
    }))?;
    let s = Arc::clone(store);
    pump.add(Box::new(ServiceItem {
        server: server::<rcl::SetParametersRequest, rcl::SetParametersAtomicallyResponse>(
            node,
            fqn,
            "set_parameters_atomically",
            "SetParametersAtomically",
        )?,
        handler: move |r: rcl::SetParametersRequest| rcl::SetParametersAtomicallyResponse {
            result: result(
                s.set_atomically(
                    r.parameter
                        .into_iter()
                        .map(|p| (p.name, ParamValue::from(p.value)))
                        .collect(),
                ),
            ),
        },
        name: "set_parameters_atomically",
    }))?;
    Ok(())
}
