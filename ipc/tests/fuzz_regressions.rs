//! Every input the fuzz campaign of the robot messages found (`fuzz/regressions/ipc/`),
//! replayed exactly as the target ran it: validation and the planner's reading of a message
//! return, never panic, and agree. See `fuzz/README.md`.

#[path = "../../fuzz/src/messages.rs"]
mod messages;
#[path = "../../fuzz/src/regressions.rs"]
mod regressions;

#[test]
fn message_regressions() {
    regressions::replay("ipc", |data| {
        let _ = messages::message_input(data);
    });
}

/// The target's encoding of `msg` (selector `selector`, then its bytes).
fn input(selector: u8, msg: &impl bytemuck::Pod) -> Vec<u8> {
    let mut data = vec![selector];
    data.extend_from_slice(bytemuck::bytes_of(msg));
    data
}

#[test]
fn the_target_reaches_the_reader() {
    let fp = messages::DOMAIN.fingerprint;
    let name = |s: &str| spatula_ipc::Name::new(s).unwrap();
    // Stamped now: a view stamped 0 (not stamped), or older than 10 s, is refused.
    let mut obs = spatula_ipc::Observation::new(fp, 1, spatula_ipc::sim::now_ns(), name("table1"));
    let fork = spatula_ipc::Pose::from_xyz_yaw(0.26, 0.18, 0.0, 0.0);
    obs.push(spatula_ipc::ObservedObject::new(
        name("fork1"),
        name("fork"),
        fork,
        0.04,
        0.16,
    ))
    .unwrap();
    assert!(messages::message_input(&input(0, &obs)));
    // a fingerprint the target may overwrite, or must keep
    obs.fingerprint = fp ^ 1;
    assert!(messages::message_input(&input(0, &obs)));
    assert!(!messages::message_input(&input(
        messages::KEEP_FINGERPRINT,
        &obs
    )));
    // the same bytes read as a goal: no op, refused
    assert!(!messages::message_input(&input(1, &obs)));
    let goal = spatula_ipc::GoalRequest::add(fp, 7, name("on"), &[name("cup1"), name("table1")]);
    assert!(messages::message_input(&input(1, &goal.unwrap())));
    assert!(!messages::message_input(&[]));
}
