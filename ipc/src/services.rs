//! iceoryx2 services: names, QoS, isolated configs, and typed ports.
//!
//! Every topic is a publish-subscribe service plus an event service of the same name: an
//! [`Outbox`] publishes then notifies, an [`Inbox`] hands its [`Listener`] to a
//! [`WaitSet`] and [`Inbox::drain`]s when woken. Pub/sub alone never
//! wakes anybody.
//!
//! | topic | service | direction | QoS |
//! |---|---|---|---|
//! | [`Topic::Observation`] | `spatula/<robot>/observation` | perception → planner | safe overflow, history 4, buffer 4 |
//! | [`Topic::Goal`] | `spatula/<robot>/goal` | clients → planner | safe overflow, history 0, buffer 64 (2 × `MAX_GOALS`) |
//! | [`Topic::Plan`] | `spatula/<robot>/plan` | planner → control | safe overflow, history 1 (latched), buffer 2 |
//! | [`Topic::Feedback`] | `spatula/<robot>/feedback` | control → planner | safe overflow, history 0, buffer 16 |
//! | [`Topic::Status`] | `spatula/<robot>/status` | planner → monitors | safe overflow, history 1 (latched), buffer 2 |
//!
//! Besides, the event service `spatula/<robot>/joined` (no payload, see [`crate::joined`]): a
//! new subscriber of a topic with history (observations, plans, status) notifies it, and the
//! publishers (perception, the planner) hand it their history at once. A restarted planner thus
//! gets perception's last observations without perception publishing again.
//!
//! Every peer must create or open a service with the same [`Qos`] (or weaker requirements):
//! QoS given on open are minimum requirements, checked against the creator's.

use iceoryx2::node::NodeCreationFailure;
use iceoryx2::port::listener::{Listener, ListenerCreateError, ListenerWaitError};
use iceoryx2::port::notifier::{Notifier, NotifierCreateError, NotifierNotifyError};
use iceoryx2::port::publisher::{Publisher, PublisherCreateError};
use iceoryx2::port::subscriber::{Subscriber, SubscriberCreateError};
use iceoryx2::port::update_connections::{ConnectionFailure, UpdateConnections};
use iceoryx2::port::{LoanError, ReceiveError, SendError};
use iceoryx2::prelude::*;
use iceoryx2::service::builder::event::EventOpenOrCreateError;
use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenOrCreateError;

use crate::error::MessageError;
use crate::Message;

/// The iceoryx2 service flavour Spatula uses: inter-process, single-threaded ports.
pub type Transport = ipc::Service;

/// The robot name of every process when none is given.
pub const DEFAULT_ROBOT: &str = "robot";

/// The iceoryx2 prefix of every process when none is given: shared by every Spatula process of
/// this machine.
pub const DEFAULT_PREFIX: &str = "spatula_";

/// Why an iceoryx2 operation failed.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    /// A robot name must be 1–64 ASCII letters, digits, `_` or `-`.
    #[error("robot name {0:?} is not 1-64 of [A-Za-z0-9_-]")]
    BadRobotName(String),
    /// A prefix must be 1–64 ASCII letters, digits, `_`, `-` or `.`.
    #[error("prefix {0:?} is not 1-64 of [A-Za-z0-9_.-]")]
    BadPrefix(String),
    /// iceoryx2 refused a service, node or file name.
    #[error("{what} {name:?} is not valid: {reason}")]
    BadName {
        /// Which kind of name.
        what: &'static str,
        /// The name.
        name: String,
        /// Why (iceoryx2's error, formatted).
        reason: String,
    },
    /// The domain does not fit the messages (see [`crate::fits`]).
    #[error("{0}")]
    DoesNotFit(#[from] crate::fits::DoesNotFit),
    /// The node could not be created.
    #[error("cannot create node: {0}")]
    Node(#[from] NodeCreationFailure),
    /// The publish-subscribe service could not be opened or created (e.g. `IncompatibleTypes`:
    /// a peer uses another layout version or type name; incompatible QoS).
    #[error("cannot open or create publish-subscribe service {service:?}: {source}")]
    PubSubService {
        /// The service name.
        service: String,
        /// Why.
        source: PublishSubscribeOpenOrCreateError,
    },
    /// The event service could not be opened or created.
    #[error("cannot open or create event service {service:?}: {source}")]
    EventService {
        /// The service name.
        service: String,
        /// Why.
        source: EventOpenOrCreateError,
    },
    /// The publisher could not be created (e.g. more publishers than `max_publishers`).
    #[error("cannot create publisher: {0}")]
    Publisher(#[from] PublisherCreateError),
    /// The subscriber could not be created (e.g. more subscribers than `max_subscribers`).
    #[error("cannot create subscriber: {0}")]
    Subscriber(#[from] SubscriberCreateError),
    /// The notifier could not be created.
    #[error("cannot create notifier: {0}")]
    Notifier(#[from] NotifierCreateError),
    /// The listener could not be created.
    #[error("cannot create listener: {0}")]
    Listener(#[from] ListenerCreateError),
    /// No sample could be loaned (all loaned or the segment is exhausted).
    #[error("cannot loan a sample: {0}")]
    Loan(#[from] LoanError),
    /// The sample could not be sent.
    #[error("cannot send: {0}")]
    Send(#[from] SendError),
    /// The listeners could not be notified.
    #[error("cannot notify: {0}")]
    Notify(#[from] NotifierNotifyError),
    /// Receiving a sample failed.
    #[error("cannot receive: {0}")]
    Receive(#[from] ReceiveError),
    /// Consuming the listener's events failed.
    #[error("cannot consume events: {0}")]
    Wait(#[from] ListenerWaitError),
    /// Connecting to new subscribers failed.
    #[error("cannot update connections: {0}")]
    Connection(#[from] ConnectionFailure),
    /// A WaitSet could not be created, attached to, or run.
    #[error("waitset: {0}")]
    WaitSet(String),
    /// The flight recorder could not write its file (see [`crate::record`]).
    #[error("{0}")]
    Recording(#[from] crate::record::writer::RecordError),
    /// A thread could not be started.
    #[error("cannot start a thread: {0}")]
    Thread(String),
    /// The node list could not be read (see [`crate::peers`]).
    #[error("cannot list the nodes: {0}")]
    NodeList(String),
    /// Another planner runs for this robot and prefix (see [`crate::serve::lock`]).
    #[error(
        "another planner (pid {pid}) serves robot `{robot}` under prefix `{prefix}` (it holds \
         {path}); stop it first, or use another --robot or --prefix"
    )]
    TwinPlanner {
        /// The other planner's process id, as its lock file says (0: not written yet).
        pid: u32,
        /// The robot.
        robot: String,
        /// The prefix.
        prefix: String,
        /// The lock file.
        path: String,
    },
    /// The planner's journal (`--state DIR`) could not be read, written, or taken over (see
    /// [`crate::serve::journal`]).
    #[error("journal {path}: {reason}")]
    Journal {
        /// The journal file (or its directory).
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// The simulated robot's record (`sim --record FILE`) could not be read or written (see
    /// [`crate::sim::record`]).
    #[error("record {path}: {reason}")]
    Record {
        /// The record file.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// The planner's lock file could not be made or taken.
    #[error("cannot take the planner lock {path}: {source}")]
    Lock {
        /// The lock file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The planning thread's scheduling (`serve --fifo`, `--cpu`) was refused.
    #[error("the planning thread: {0}")]
    Sched(#[from] crate::sched::SchedError),
}

/// The five topics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Topic {
    /// [`Observation`](crate::perception_to_planner::Observation)s, perception → planner.
    Observation,
    /// [`GoalRequest`](crate::client_to_planner::GoalRequest)s, clients → planner.
    Goal,
    /// [`PlanMessage`](crate::planner_to_control::PlanMessage)s, planner → control.
    Plan,
    /// [`ActionFeedback`](crate::control_to_planner::ActionFeedback), control → planner.
    Feedback,
    /// [`PlannerStatus`](crate::planner_status::PlannerStatus), planner → monitors.
    Status,
}

/// The quality of service of one topic; the same for its pub/sub and its event service.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Qos {
    /// Newest wins when a subscriber's buffer is full (never blocks the sender).
    pub enable_safe_overflow: bool,
    /// Samples a late subscriber gets on connecting.
    pub history_size: usize,
    /// Samples a subscriber can hold unread.
    pub subscriber_max_buffer_size: usize,
    /// Samples a subscriber can hold borrowed at once.
    pub subscriber_max_borrowed_samples: usize,
    /// Publishers (and notifiers) at most.
    pub max_publishers: usize,
    /// Subscribers (and listeners) at most.
    pub max_subscribers: usize,
    /// Nodes that may open the service at once.
    pub max_nodes: usize,
}

impl Topic {
    /// All topics.
    pub const ALL: [Topic; 5] = [
        Topic::Observation,
        Topic::Goal,
        Topic::Plan,
        Topic::Feedback,
        Topic::Status,
    ];

    /// The last part of the service name.
    pub fn suffix(self) -> &'static str {
        match self {
            Topic::Observation => "observation",
            Topic::Goal => "goal",
            Topic::Plan => "plan",
            Topic::Feedback => "feedback",
            Topic::Status => "status",
        }
    }

    /// Whether the planner publishes the topic with history (plans, status).
    pub fn latched_by_planner(self) -> bool {
        matches!(self, Topic::Plan | Topic::Status)
    }

    /// Whether the topic's publishers keep a history (observations, plans, status): a new
    /// subscriber announces itself ([`crate::joined`]) to be handed it.
    pub fn has_history(self) -> bool {
        self.qos().history_size > 0
    }

    /// The topic's QoS (see the table in the [module docs](self)).
    pub fn qos(self) -> Qos {
        let base = Qos {
            enable_safe_overflow: true,
            history_size: 0,
            subscriber_max_buffer_size: 2,
            subscriber_max_borrowed_samples: 2,
            max_publishers: 2,
            max_subscribers: 4,
            max_nodes: 16,
        };
        match self {
            // History as deep as the buffer: a planner that starts (or restarts) while perception
            // runs gets its last 4 observations, the latest of each support as long as
            // perception observes at most 4 supports per round.
            Topic::Observation => Qos {
                history_size: 4,
                subscriber_max_buffer_size: 4,
                ..base
            },
            Topic::Goal => Qos {
                subscriber_max_buffer_size: 2 * crate::limits::MAX_GOALS,
                max_publishers: 4,
                max_subscribers: 2,
                ..base
            },
            Topic::Plan => Qos {
                history_size: 1,
                ..base
            },
            Topic::Feedback => Qos {
                subscriber_max_buffer_size: 16,
                ..base
            },
            Topic::Status => Qos {
                history_size: 1,
                max_subscribers: 8,
                ..base
            },
        }
    }

    /// `spatula/<robot>/<suffix>`.
    ///
    /// # Errors
    /// [`IpcError::BadRobotName`] unless `robot` is 1–64 of `[A-Za-z0-9_-]`.
    pub fn service_path(self, robot: &str) -> Result<String, IpcError> {
        if !is_robot_name(robot) {
            return Err(IpcError::BadRobotName(robot.to_string()));
        }
        Ok(format!("spatula/{robot}/{}", self.suffix()))
    }

    /// The iceoryx2 service name [`service_path`](Self::service_path).
    ///
    /// # Errors
    /// As [`service_path`](Self::service_path); [`IpcError::BadName`] if iceoryx2 refuses it.
    pub fn service_name(self, robot: &str) -> Result<ServiceName, IpcError> {
        let path = self.service_path(robot)?;
        ServiceName::new(&path).map_err(|e| IpcError::BadName {
            what: "service name",
            name: path,
            reason: format!("{e:?}"),
        })
    }
}

impl IpcError {
    /// A WaitSet error of any kind, kept as its debug text (iceoryx2's WaitSet errors are
    /// several types).
    pub fn waitset(e: impl std::fmt::Debug) -> IpcError {
        IpcError::WaitSet(format!("{e:?}"))
    }
}

/// Runs `f` with a [`WaitSet`] that each of `listeners` wakes: created and attached here,
/// detached when `f` returns (a WaitSet's attachments borrow it, so they live in this frame).
pub fn with_waitset<R, E: From<IpcError>>(
    listeners: &[&Listener<Transport>],
    f: impl FnOnce(&WaitSet<Transport>) -> Result<R, E>,
) -> Result<R, E> {
    let waitset = WaitSetBuilder::new()
        .create::<Transport>()
        .map_err(IpcError::waitset)?;
    let mut guards = Vec::with_capacity(listeners.len());
    for listener in listeners {
        guards.push(
            waitset
                .attach_notification(*listener)
                .map_err(IpcError::waitset)?,
        );
    }
    f(&waitset)
}

/// Whether `robot` may name a robot: 1–64 of `[A-Za-z0-9_-]` (valid in iceoryx2 service names
/// and as one chunk of a Zenoh key expression).
pub fn is_robot_name(robot: &str) -> bool {
    !robot.is_empty()
        && robot.len() <= 64
        && robot
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
}

/// A default iceoryx2 config (no config file is read) whose files all start with `prefix`:
/// processes with different prefixes never see each other's services (one prefix per robot, or
/// per test).
///
/// # Errors
/// [`IpcError::BadPrefix`] unless `prefix` is 1–64 of `[A-Za-z0-9_.-]`.
pub fn config_with_prefix(prefix: &str) -> Result<Config, IpcError> {
    let ok = !prefix.is_empty()
        && prefix.len() <= 64
        && prefix
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"_-.".contains(&b));
    if !ok {
        return Err(IpcError::BadPrefix(prefix.to_string()));
    }
    let mut cfg = Config::default();
    cfg.global.prefix = FileName::new(prefix.as_bytes()).map_err(|e| IpcError::BadName {
        what: "prefix",
        name: prefix.to_string(),
        reason: format!("{e:?}"),
    })?;
    Ok(cfg)
}

/// A prefix no other process or thread uses: `sp_<tag>_<pid>_<counter>_<nanos>_` (tag cut to
/// 16 characters of `[A-Za-z0-9_]`). For tests, with [`config_with_prefix`] and
/// [`remove_shm_files`].
pub fn unique_prefix(tag: &str) -> String {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let tag: String = tag
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '_')
        .take(16)
        .collect();
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    format!(
        "sp_{tag}_{}_{}_{nanos}_",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )
}

/// Removes `/dev/shm/<prefix>*` and returns how many files went. Only for a prefix no running
/// process uses (a test's own [`unique_prefix`]): iceoryx2 leaves a small node-counter segment
/// per prefix behind by design.
///
/// # Errors
/// Reading `/dev/shm` or removing a file failed.
pub fn remove_shm_files(prefix: &str) -> std::io::Result<usize> {
    if prefix.is_empty() {
        return Ok(0);
    }
    let mut n = 0;
    for entry in std::fs::read_dir("/dev/shm")? {
        let entry = entry?;
        if entry
            .file_name()
            .as_encoded_bytes()
            .starts_with(prefix.as_bytes())
        {
            std::fs::remove_file(entry.path())?;
            n += 1;
        }
    }
    Ok(n)
}

/// A node named `name` (≤ 128 bytes) with `config`.
///
/// # Errors
/// [`IpcError::BadName`] for the name, [`IpcError::Node`] if iceoryx2 cannot create it.
pub fn node(name: &str, config: &Config) -> Result<Node<Transport>, IpcError> {
    let node_name = NodeName::new(name).map_err(|e| IpcError::BadName {
        what: "node name",
        name: name.to_string(),
        reason: format!("{e:?}"),
    })?;
    Ok(NodeBuilder::new()
        .name(&node_name)
        .config(config)
        .create::<Transport>()?)
}

type PubSub<T> = iceoryx2::service::port_factory::publish_subscribe::PortFactory<Transport, T, ()>;
type Event = iceoryx2::service::port_factory::event::PortFactory<Transport>;

/// Opens (or creates) the pub/sub and event services of `T`'s topic for `robot`.
fn open_services<T: Message>(
    node: &Node<Transport>,
    robot: &str,
) -> Result<(PubSub<T>, Event), IpcError> {
    let name = T::TOPIC.service_name(robot)?;
    let q = T::TOPIC.qos();
    let pubsub = node
        .service_builder(&name)
        .publish_subscribe::<T>()
        .enable_safe_overflow(q.enable_safe_overflow)
        .history_size(q.history_size)
        .subscriber_max_buffer_size(q.subscriber_max_buffer_size)
        .subscriber_max_borrowed_samples(q.subscriber_max_borrowed_samples)
        .max_publishers(q.max_publishers)
        .max_subscribers(q.max_subscribers)
        .max_nodes(q.max_nodes)
        .open_or_create()
        .map_err(|source| IpcError::PubSubService {
            service: name.to_string(),
            source,
        })?;
    let event = node
        .service_builder(&name)
        .event()
        .max_notifiers(q.max_publishers)
        .max_listeners(q.max_subscribers)
        .max_nodes(q.max_nodes)
        .open_or_create()
        .map_err(|source| IpcError::EventService {
            service: name.to_string(),
            source,
        })?;
    Ok((pubsub, event))
}

/// The sending end of a topic: a publisher and a notifier on the same service name.
pub struct Outbox<T: Message> {
    publisher: Publisher<Transport, T, ()>,
    /// The chunks [`loan`](Self::loan) handed out (their payloads' addresses): each holds the
    /// message last written in it through a [`Loan`].
    loaned: std::cell::RefCell<Vec<usize>>,
    notifier: Notifier<Transport>,
    _event: Event,
    _pubsub: PubSub<T>,
}

impl<T: Message> Outbox<T> {
    /// Opens (or creates) `T`'s topic for `robot` on `node` and a publisher and notifier on it.
    ///
    /// # Errors
    /// [`IpcError`] from the names, the services or the ports.
    pub fn open(node: &Node<Transport>, robot: &str) -> Result<Self, IpcError> {
        let (pubsub, event) = open_services::<T>(node, robot)?;
        let publisher = pubsub.publisher_builder().max_loaned_samples(1).create()?;
        let notifier = event.notifier_builder().create()?;
        Ok(Outbox {
            publisher,
            loaned: std::cell::RefCell::new(Vec::new()),
            notifier,
            _event: event,
            _pubsub: pubsub,
        })
    }

    /// Publishes a copy of `msg` into a loaned sample and wakes the listeners. Returns how many
    /// subscribers got it (0: nobody listens yet; a latched topic still keeps it as history).
    ///
    /// The message is not validated here: senders build messages through the constructors.
    ///
    /// # Errors
    /// [`IpcError::Loan`], [`IpcError::Send`], [`IpcError::Notify`].
    pub fn send(&self, msg: &T) -> Result<usize, IpcError> {
        let delivered = self.publish(msg)?;
        self.notify()?;
        Ok(delivered)
    }

    /// Publishes a copy of `msg` without waking the listeners (see [`notify`](Self::notify)):
    /// for a sender that publishes a burst and wakes the subscribers once. Returns how many
    /// subscribers got it.
    ///
    /// # Errors
    /// [`IpcError::Loan`], [`IpcError::Send`].
    pub fn publish(&self, msg: &T) -> Result<usize, IpcError> {
        let sample = self.publisher.loan_uninit()?;
        // What `loan` hands out next in this chunk is no longer known to be empty but for what
        // `clear` writes over.
        let chunk = sample.payload().as_ptr() as usize;
        self.loaned.borrow_mut().retain(|&c| c != chunk);
        // write_payload copies every byte of `T`, padding included (there is none: Pod), so a
        // reused chunk keeps nothing of the previous message.
        let sample = sample.write_payload(*msg);
        Ok(sample.send()?)
    }

    /// Loans a sample for a message written in place ([`Loan::payload_mut`], then
    /// [`Loan::send`]): no message is built elsewhere and copied in. Its payload is an empty
    /// message, all zeros: a chunk this outbox never loaned is zeroed whole; one it loaned
    /// before still holds the message last written in it there (nobody else writes in this
    /// publisher's chunks), which `clear` makes all zeros again, writing only what that message
    /// used (for a plan, [`PlanMessage::clear`](crate::PlanMessage::clear)). The publisher lends
    /// one sample at a time.
    ///
    /// # Errors
    /// [`IpcError::Loan`] (one is loaned already, or the segment is exhausted).
    pub fn loan(&self, clear: impl FnOnce(&mut T)) -> Result<Loan<T>, IpcError> {
        let mut sample = self.publisher.loan_uninit()?;
        let chunk = sample.payload().as_ptr() as usize;
        let mut loaned = self.loaned.borrow_mut();
        let reused = loaned.contains(&chunk);
        if !reused {
            // SAFETY: the pointer is the loaned chunk's payload, valid for one `T`, written by
            // nobody else while it is loaned.
            unsafe { sample.payload_mut().as_mut_ptr().write_bytes(0, 1) };
            loaned.push(chunk);
        }
        // SAFETY: every byte is initialised: just zeroed, or, in a chunk loaned before, a whole
        // message written there through a `Loan` (a chunk `publish` wrote in is forgotten, see
        // there), which nobody else writes in; and any bytes are a valid `T` (`Message: Pod`).
        let mut sample = unsafe { sample.assume_init() };
        if reused {
            clear(sample.payload_mut());
        }
        Ok(Loan(sample))
    }

    /// Wakes the listeners: the subscribers then take in what was published.
    ///
    /// # Errors
    /// [`IpcError::Notify`].
    pub fn notify(&self) -> Result<(), IpcError> {
        self.notifier.notify()?;
        Ok(())
    }

    /// Connects to subscribers that appeared since the last send, delivering the history to
    /// them now rather than with the next send.
    ///
    /// # Errors
    /// [`IpcError::Connection`].
    pub fn update_connections(&self) -> Result<(), IpcError> {
        Ok(self.publisher.update_connections()?)
    }

    /// Hands the history to subscribers that appeared since the last send
    /// ([`update_connections`](Self::update_connections)) and wakes the listeners, so that they
    /// take it in now.
    ///
    /// # Errors
    /// [`IpcError::Connection`], [`IpcError::Notify`].
    pub fn hand_history(&self) -> Result<(), IpcError> {
        self.update_connections()?;
        self.notifier.notify()?;
        Ok(())
    }
}

/// A sample loaned from an [`Outbox`] ([`Outbox::loan`]): the message is written in its
/// payload, in shared memory, then sent (or, dropped unsent, given back).
pub struct Loan<T: Message>(iceoryx2::sample_mut::SampleMut<Transport, T, ()>);

impl<T: Message> Loan<T> {
    /// The message, as written so far.
    pub fn payload(&self) -> &T {
        self.0.payload()
    }

    /// The message, to write.
    pub fn payload_mut(&mut self) -> &mut T {
        self.0.payload_mut()
    }

    /// Delivers the message to the subscribers, without waking them ([`Outbox::notify`]).
    /// Returns how many got it.
    ///
    /// # Errors
    /// [`IpcError::Send`].
    pub fn send(self) -> Result<usize, IpcError> {
        Ok(self.0.send()?)
    }
}

/// The receiving end of a topic: a subscriber and a listener on the same service name.
pub struct Inbox<T: Message> {
    subscriber: Subscriber<Transport, T, ()>,
    listener: Listener<Transport>,
    _event: Event,
    _pubsub: PubSub<T>,
}

impl<T: Message> Inbox<T> {
    /// Opens (or creates) `T`'s topic for `robot` on `node` and a subscriber and listener on it.
    ///
    /// # Errors
    /// [`IpcError`] from the names, the services or the ports.
    pub fn open(node: &Node<Transport>, robot: &str) -> Result<Self, IpcError> {
        let (pubsub, event) = open_services::<T>(node, robot)?;
        let subscriber = pubsub.subscriber_builder().create()?;
        let listener = event.listener_builder().create()?;
        if T::TOPIC.has_history() {
            // The publishers (the planner, perception) hand us their history as soon as they
            // hear of us.
            crate::joined::announce(node, robot)?;
        }
        Ok(Inbox {
            subscriber,
            listener,
            _event: event,
            _pubsub: pubsub,
        })
    }

    /// How many publishers the topic has now (of every process on the bus).
    pub fn publishers(&self) -> usize {
        self._pubsub.dynamic_config().number_of_publishers()
    }

    /// The listener, to attach to a [`WaitSet`]
    /// (`waitset.attach_notification(inbox.listener())`).
    pub fn listener(&self) -> &Listener<Transport> {
        &self.listener
    }

    /// Whether a sample is waiting: a look at shared memory, no system call.
    ///
    /// # Errors
    /// [`IpcError::Connection`].
    pub fn has_samples(&self) -> Result<bool, IpcError> {
        Ok(self.subscriber.has_samples()?)
    }

    /// Consumes the pending events, then hands every pending sample to `f`, oldest first, and
    /// returns how many there were. Samples are not validated (see [`drain_checked`](Self::drain_checked)).
    ///
    /// Events go first: a sample that lands meanwhile is still read now (its event merely wakes
    /// the WaitSet once more, for a drain of 0), whereas the other order could consume the event
    /// of a sample left unread.
    ///
    /// # Errors
    /// [`IpcError::Wait`], [`IpcError::Receive`].
    pub fn drain(&self, mut f: impl FnMut(&T)) -> Result<usize, IpcError> {
        self.drain_from(|_, m| f(m))
    }

    /// As [`drain`](Self::drain), but hands `f` the sender of each sample too: iceoryx2's id of
    /// the publisher port, from the sample's header (unique per port; a restarted process has
    /// a new one).
    ///
    /// # Errors
    /// As [`drain`](Self::drain).
    pub fn drain_from(&self, f: impl FnMut(u128, &T)) -> Result<usize, IpcError> {
        self.consume_events()?;
        self.receive_from(f)
    }

    /// Hands every pending sample to `f` with its sender, as [`drain_from`](Self::drain_from)
    /// does, but leaves the events (their system calls) for later: the caller must
    /// [`consume_events`](Self::consume_events), then look for samples once more
    /// ([`has_samples`](Self::has_samples)), before it blocks on the listener again.
    ///
    /// # Errors
    /// [`IpcError::Receive`].
    pub fn receive_from(&self, mut f: impl FnMut(u128, &T)) -> Result<usize, IpcError> {
        let mut n = 0;
        while let Some(sample) = self.subscriber.receive()? {
            f(sample.header().publisher_id().value(), sample.payload());
            n += 1;
        }
        Ok(n)
    }

    /// Consumes the listener's pending events (without blocking).
    ///
    /// # Errors
    /// [`IpcError::Wait`].
    pub fn consume_events(&self) -> Result<(), IpcError> {
        self.listener.try_wait(|_| {})?;
        Ok(())
    }

    /// As [`drain`](Self::drain), but hands `f` each sample validated against
    /// `expected_fingerprint`.
    ///
    /// # Errors
    /// As [`drain`](Self::drain).
    pub fn drain_checked(
        &self,
        expected_fingerprint: u64,
        mut f: impl FnMut(Result<&T, MessageError>),
    ) -> Result<usize, IpcError> {
        self.drain(|m| f(m.validate(expected_fingerprint).map(|()| m)))
    }
}
