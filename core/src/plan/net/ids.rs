//! The network's dense ids: nodes, resource instances, bounded supports.

use crate::id::typed_id;

typed_id!(
    /// A node of the network: a fluent or an action (its place in [`crate::plan::net::network::Network::nodes`]).
    pub struct NodeId;
);

typed_id!(
    /// A bounded support of the network (its place in [`crate::plan::net::network::Network::supports`]; not the object,
    /// which is [`crate::plan::net::network::SupportNet::support`]).
    pub struct SupportId;
);

typed_id!(
    /// A ground resource instance (`arm`, `located(cup1)`; its place in
    /// [`crate::plan::net::network::Network::instances`]).
    pub struct InstanceId;
);
