//! Containers of the tests (feature `runtime`): a [`coop_runtime::Container`] on a ROS domain of the
//! test's own, DDS discovery on loopback only, no signal handlers.

use coop_runtime::link_faults::LinkFaultConfig;
use coop_runtime::{Container, ContainerOptions, RosArgs};

/// A loopback container to build: [`loopback`], then options, then [`Loopback::build`].
pub struct Loopback {
    domain: u16,
    args: RosArgs,
    link_faults: Option<Option<LinkFaultConfig>>,
}

/// A container on ROS domain `domain`, loopback only, without signal handlers; ROS arguments and
/// link faults to choose.
///
/// ```
/// // ROS_DOMAIN_ID 76: this doc test's own
/// let c = coop_test_support::runtime::loopback(76)
///     .args(&["--ros-args", "-r", "__ns:=/doc"])
///     .link_faults(None)
///     .build();
/// let n = c.node("loopback").build().unwrap();
/// assert_eq!(n.fully_qualified_name(), "/doc/loopback");
/// ```
pub fn loopback(domain: u16) -> Loopback {
    Loopback {
        domain,
        args: RosArgs::default(),
        link_faults: None,
    }
}

/// [`loopback`]`(domain).build()`: no ROS arguments, the environment's link faults.
pub fn loopback_container(domain: u16) -> Container {
    loopback(domain).build()
}

/// The options of [`loopback`]: `domain`, loopback only, no signal handlers.
pub fn loopback_options(domain: u16) -> ContainerOptions {
    ContainerOptions {
        domain_id: Some(domain),
        localhost_only: Some(true),
        signal_handlers: false,
    }
}

impl Loopback {
    /// The container's command line (parsed as [`RosArgs::parse`]; fails on a bad one).
    pub fn args(mut self, args: &[&str]) -> Loopback {
        self.args = RosArgs::parse(args)
            .unwrap_or_else(|e| panic!("bad container arguments {args:?}: {e}"));
        self
    }

    /// Already parsed ROS arguments.
    pub fn ros_args(mut self, args: RosArgs) -> Loopback {
        self.args = args;
        self
    }

    /// These link faults instead of the environment's (`COOP_LINK_FAULTS`; `None`: none), as
    /// [`Container::with_link_faults`].
    pub fn link_faults(mut self, faults: Option<LinkFaultConfig>) -> Loopback {
        self.link_faults = Some(faults);
        self
    }

    /// The container; fails the test naming the domain.
    pub fn build(self) -> Container {
        let opts = loopback_options(self.domain);
        let c = match self.link_faults {
            None => Container::new(self.args, opts),
            Some(f) => Container::with_link_faults(self.args, opts, f),
        };
        c.unwrap_or_else(|e| panic!("loopback container on domain {}: {e}", self.domain))
    }
}
