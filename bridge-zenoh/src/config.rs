//! What the bridge is asked to do: the command line ([`BridgeConfig`], parsed by clap), the
//! Zenoh session's configuration ([`zenoh_config`]) and the key expressions ([`Keys`]).
//!
//! # Zenoh configuration rules
//!
//! The session starts from `--config FILE` (JSON5, `.json5`/`.json`/`.yaml`) if given, else
//! from Zenoh's defaults, and then:
//!
//! * `mode` is `peer` unless the file says otherwise;
//! * multicast scouting and gossip scouting are **off** unless the file turns them on
//!   explicitly (Zenoh's own default is on; only a config file can turn them on here);
//! * `--listen` (repeatable) replaces the file's listen endpoints; with no `--listen`, the
//!   file's are kept if it names any; otherwise the bridge listens on
//!   [`DEFAULT_LISTEN`] (loopback only), or nowhere when it connects (`--connect` or the
//!   file's `connect`). Zenoh's default — every interface, a random port — is never used: to
//!   listen on every interface, ask for it (`--listen tcp/0.0.0.0:7447`);
//! * `--connect` (repeatable) replaces the file's connect endpoints.

use std::path::PathBuf;

use crate::error::BridgeError;

/// The iceoryx2 prefix when none is given: the one `spatula serve` uses by default.
pub use spatula_ipc::services::DEFAULT_PREFIX;

/// The robot name when none is given: the one `spatula serve` uses by default.
pub use spatula_ipc::services::DEFAULT_ROBOT;

/// Where the bridge listens when neither the command line nor a config file says: loopback
/// only, Zenoh's usual port.
pub const DEFAULT_LISTEN: &str = "tcp/127.0.0.1:7447";

/// Observations forwarded per second at most, by default.
pub const DEFAULT_MAX_OBSERVATION_HZ: f64 = 5.0;

const ABOUT: &str = "Forwards the planner's plan, status, observations and feedback (iceoryx2, \
robot NAME, prefix P) to Zenoh as JSON under spatula/NAME/{plan,status,observation,feedback}; \
answers queries on spatula/NAME/state; declares the liveliness token spatula/NAME/alive.";

fn exit_status() -> String {
    format!(
        "Exit status: {} stopped by SIGINT/SIGTERM, {} failure, {} bad input",
        crate::EXIT_OK,
        crate::EXIT_FAILED,
        crate::EXIT_BAD_INPUT
    )
}

/// A finite number of zero or more.
fn non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err("expected a finite number of 0 or more".into()),
    }
}

/// How to run the bridge: its command line (`spatula-bridge --help`).
#[derive(Clone, Debug, PartialEq, clap::Parser)]
#[command(name = "spatula-bridge", version, about = ABOUT, after_help = exit_status())]
pub struct BridgeConfig {
    /// The domain files, in order (as `spatula serve` reads them).
    #[arg(
        required = true,
        value_name = "FILE",
        help = "The domain files the planner serves, in order (their fingerprint checks every \
                message)"
    )]
    pub files: Vec<String>,
    /// The robot's name: iceoryx2 services and Zenoh keys are `spatula/<robot>/...`.
    #[arg(long, value_name = "NAME", default_value = DEFAULT_ROBOT,
          help = "Robot name: services and keys are spatula/NAME/...")]
    pub robot: String,
    /// The iceoryx2 prefix of the robot's processes.
    #[arg(long, value_name = "P", default_value = DEFAULT_PREFIX,
          help = "iceoryx2 prefix of the robot's processes")]
    pub prefix: String,
    /// Zenoh endpoints to listen on (`--listen`); see the [module docs](self).
    #[arg(
        long,
        value_name = "ENDPOINT",
        help = "Zenoh endpoint to listen on, repeatable [default: tcp/127.0.0.1:7447, none when \
                connecting]; tcp/0.0.0.0:7447 listens on every interface"
    )]
    pub listen: Vec<String>,
    /// Zenoh endpoints to connect to (`--connect`).
    #[arg(
        long,
        value_name = "ENDPOINT",
        help = "Zenoh endpoint to connect to, repeatable (e.g. tcp/10.0.0.5:7447)"
    )]
    pub connect: Vec<String>,
    /// A Zenoh configuration file (`--config`).
    #[arg(
        long = "config",
        value_name = "FILE.json5",
        help = "Zenoh JSON5 config file (the only way to turn scouting on)"
    )]
    pub config_file: Option<PathBuf>,
    /// Observations forwarded per second at most, keeping the latest; `0` forwards all.
    #[arg(
        long,
        value_name = "HZ",
        value_parser = non_negative,
        allow_negative_numbers = true,
        default_value_t = DEFAULT_MAX_OBSERVATION_HZ,
        help = "Forward at most HZ observations per second, the latest (0 = all)"
    )]
    pub max_observation_hz: f64,
    /// Whether goals received on `spatula/<robot>/goal` are handed to the planner.
    #[arg(
        long,
        help = "Accept goals on spatula/NAME/goal [default: off, the bridge is read-only]"
    )]
    pub allow_goals: bool,
}

impl BridgeConfig {
    /// Defaults for `files`: robot [`DEFAULT_ROBOT`], prefix [`DEFAULT_PREFIX`], no endpoint
    /// given (so [`DEFAULT_LISTEN`]), no config file, [`DEFAULT_MAX_OBSERVATION_HZ`],
    /// read-only.
    pub fn new(files: Vec<String>) -> BridgeConfig {
        BridgeConfig {
            files,
            robot: DEFAULT_ROBOT.into(),
            prefix: DEFAULT_PREFIX.into(),
            listen: Vec::new(),
            connect: Vec::new(),
            config_file: None,
            max_observation_hz: DEFAULT_MAX_OBSERVATION_HZ,
            allow_goals: false,
        }
    }
}

/// The Zenoh keys of one robot.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Keys {
    /// `spatula/<robot>/plan`: every plan, as JSON.
    pub plan: String,
    /// `spatula/<robot>/status`: every status, as JSON.
    pub status: String,
    /// `spatula/<robot>/observation`: observations (rate-limited), as JSON.
    pub observation: String,
    /// `spatula/<robot>/feedback`: every action feedback, as JSON.
    pub feedback: String,
    /// `spatula/<robot>/goal`: goals in (only with `--allow-goals`).
    pub goal: String,
    /// `spatula/<robot>/goal_refused`: why a goal from Zenoh was refused,
    /// `{"id": N or null, "reason": "..."}` (only with `--allow-goals`).
    pub goal_refused: String,
    /// `spatula/<robot>/state`: the queryable answering with the last plan and status.
    pub state: String,
    /// `spatula/<robot>/alive`: the bridge's liveliness token.
    pub alive: String,
}

impl Keys {
    /// The keys of `robot`.
    ///
    /// # Errors
    /// [`BridgeError::BadRobot`] unless `robot` is 1–64 of `[A-Za-z0-9_-]` (the same rule as
    /// the iceoryx2 service names; such a name is always a valid key expression chunk).
    pub fn new(robot: &str) -> Result<Keys, BridgeError> {
        if !spatula_ipc::services::is_robot_name(robot) {
            return Err(BridgeError::BadRobot(robot.to_string()));
        }
        let key = |what: &str| format!("spatula/{robot}/{what}");
        Ok(Keys {
            plan: key("plan"),
            status: key("status"),
            observation: key("observation"),
            feedback: key("feedback"),
            goal: key("goal"),
            goal_refused: key("goal_refused"),
            state: key("state"),
            alive: key("alive"),
        })
    }
}

fn insert(config: &mut zenoh::Config, key: &str, value: &str) -> Result<(), BridgeError> {
    config
        .insert_json5(key, value)
        .map_err(|source| BridgeError::ZenohConfig {
            what: format!("{key} = {value}"),
            source,
        })
}

/// Whether `key` of `config` is unset or still Zenoh's default.
fn is_default(config: &zenoh::Config, key: &str) -> bool {
    match config.get_json(key) {
        Ok(v) => v == "null" || zenoh::Config::default().get_json(key).is_ok_and(|d| d == v),
        Err(_) => true,
    }
}

/// Whether `key` of `config` is an empty list (or unset).
fn is_empty_list(config: &zenoh::Config, key: &str) -> bool {
    config.get_json(key).map_or(true, |v| {
        v == "null" || v.replace(char::is_whitespace, "") == "[]"
    })
}

/// The Zenoh session configuration for `bridge` (see the [module docs](self) for the rules).
///
/// # Errors
/// [`BridgeError::ZenohConfig`] if the file cannot be read, or an endpoint is not valid.
pub fn zenoh_config(bridge: &BridgeConfig) -> Result<zenoh::Config, BridgeError> {
    session_config(&Endpoints {
        listen: &bridge.listen,
        connect: &bridge.connect,
        config_file: bridge.config_file.as_deref(),
    })
}

/// Where a Zenoh session listens and connects, as a command line gives it: the part of
/// [`BridgeConfig`] that `spatula-monitor` shares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Endpoints<'a> {
    /// `--listen` endpoints (replace the file's).
    pub listen: &'a [String],
    /// `--connect` endpoints (replace the file's).
    pub connect: &'a [String],
    /// `--config FILE.json5`.
    pub config_file: Option<&'a std::path::Path>,
}

/// The Zenoh session configuration for `endpoints`, by the rules of the [module docs](self):
/// the one function behind the bridge's and the monitor's sessions.
///
/// # Errors
/// [`BridgeError::ZenohConfig`] if the file cannot be read, or an endpoint is not valid.
pub fn session_config(endpoints: &Endpoints<'_>) -> Result<zenoh::Config, BridgeError> {
    let mut c = match endpoints.config_file {
        Some(path) => {
            zenoh::Config::from_file(path).map_err(|source| BridgeError::ZenohConfig {
                what: path.display().to_string(),
                source,
            })?
        }
        None => zenoh::Config::default(),
    };
    let from_file = endpoints.config_file.is_some();
    if !from_file || is_default(&c, "mode") {
        insert(&mut c, "mode", r#""peer""#)?;
    }
    for key in ["scouting/multicast/enabled", "scouting/gossip/enabled"] {
        if !from_file || c.get_json(key).map_or(true, |v| v == "null") {
            insert(&mut c, key, "false")?;
        }
    }
    let list = |v: &[String]| serde_json::Value::from(v.to_vec()).to_string();
    if !endpoints.connect.is_empty() {
        insert(&mut c, "connect/endpoints", &list(endpoints.connect))?;
    }
    let connects = !is_empty_list(&c, "connect/endpoints");
    if !endpoints.listen.is_empty() {
        insert(&mut c, "listen/endpoints", &list(endpoints.listen))?;
    } else if !from_file || is_default(&c, "listen/endpoints") {
        let listen = if connects {
            Vec::new()
        } else {
            vec![DEFAULT_LISTEN.to_string()]
        };
        insert(&mut c, "listen/endpoints", &list(&listen))?;
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    fn parse(s: &str) -> Result<BridgeConfig, clap::Error> {
        BridgeConfig::try_parse_from(std::iter::once("spatula-bridge").chain(s.split_whitespace()))
    }

    fn run(s: &str) -> BridgeConfig {
        parse(s).unwrap_or_else(|e| panic!("{e}"))
    }

    fn get(c: &zenoh::Config, key: &str) -> serde_json::Value {
        serde_json::from_str(&c.get_json(key).unwrap()).unwrap()
    }

    #[test]
    fn command_line() {
        let c = run(
            "d.spl p.spl --robot r1 --prefix px --listen tcp/127.0.0.1:1 \
                     --listen tcp/127.0.0.1:2 --connect tcp/127.0.0.1:3 --allow-goals \
                     --max-observation-hz 2.5 --config z.json5",
        );
        assert_eq!(c.files, ["d.spl", "p.spl"]);
        assert_eq!((c.robot.as_str(), c.prefix.as_str()), ("r1", "px"));
        assert_eq!(c.listen, ["tcp/127.0.0.1:1", "tcp/127.0.0.1:2"]);
        assert_eq!(c.connect, ["tcp/127.0.0.1:3"]);
        assert!(c.allow_goals);
        assert_eq!(c.max_observation_hz, 2.5);
        assert_eq!(c.config_file, Some(PathBuf::from("z.json5")));

        let d = run("d.spl");
        assert_eq!(d, BridgeConfig::new(vec!["d.spl".into()]));
        assert!(!d.allow_goals);
        assert_eq!(d.max_observation_hz, 5.0);

        let kind = |s: &str| parse(s).map(|_| ()).map_err(|e| e.kind());
        use clap::error::ErrorKind as K;
        assert_eq!(kind("--help"), Err(K::DisplayHelp));
        assert_eq!(kind("--version"), Err(K::DisplayVersion));
        assert_eq!(kind("--robot r"), Err(K::MissingRequiredArgument));
        assert_eq!(kind("d.spl --robot"), Err(K::InvalidValue));
        assert_eq!(kind("d.spl --goals"), Err(K::UnknownArgument));
        for bad in ["-1", "nan", "fast", "inf"] {
            assert_eq!(
                kind(&format!("d.spl --max-observation-hz {bad}")),
                Err(K::ValueValidation),
                "{bad}"
            );
        }
        assert_eq!(
            parse("d.spl --help").map_err(|e| e.exit_code()).err(),
            Some(0)
        );
        assert_eq!(
            parse("d.spl --goals").map_err(|e| e.exit_code()).err(),
            Some(2)
        );
    }

    #[test]
    fn defaults_are_loopback_peer_without_scouting() {
        let c = zenoh_config(&run("d.spl")).unwrap();
        assert_eq!(get(&c, "mode"), "peer");
        assert_eq!(get(&c, "scouting/multicast/enabled"), false);
        assert_eq!(get(&c, "scouting/gossip/enabled"), false);
        assert_eq!(
            get(&c, "listen/endpoints"),
            serde_json::json!([DEFAULT_LISTEN])
        );
        assert_eq!(get(&c, "connect/endpoints"), serde_json::json!([]));
    }

    #[test]
    fn connecting_alone_listens_nowhere() {
        let c = zenoh_config(&run("d.spl --connect tcp/127.0.0.1:9")).unwrap();
        assert_eq!(get(&c, "listen/endpoints"), serde_json::json!([]));
        assert_eq!(
            get(&c, "connect/endpoints"),
            serde_json::json!(["tcp/127.0.0.1:9"])
        );
        let c = zenoh_config(&run(
            "d.spl --connect tcp/127.0.0.1:9 --listen tcp/0.0.0.0:7447",
        ))
        .unwrap();
        assert_eq!(
            get(&c, "listen/endpoints"),
            serde_json::json!(["tcp/0.0.0.0:7447"])
        );
    }

    #[test]
    fn bad_endpoint_is_an_error() {
        assert!(matches!(
            zenoh_config(&run("d.spl --listen nonsense")),
            Err(BridgeError::ZenohConfig { .. })
        ));
    }

    fn with_file(text: &str, extra: &str) -> zenoh::Config {
        let dir = std::env::temp_dir().join(format!(
            "spatula-bridge-config-{}-{}",
            std::process::id(),
            text.len() + extra.len()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("zenoh.json5");
        std::fs::write(&path, text).unwrap();
        let c = zenoh_config(&run(&format!("d.spl --config {} {extra}", path.display())));
        let _ = std::fs::remove_dir_all(&dir);
        c.unwrap()
    }

    #[test]
    fn only_a_config_file_turns_scouting_on() {
        let c = with_file(
            r#"{ mode: "client", scouting: { multicast: { enabled: true }, gossip: { enabled: true } },
                 listen: { endpoints: ["tcp/127.0.0.1:7999"] } }"#,
            "",
        );
        assert_eq!(get(&c, "mode"), "client");
        assert_eq!(get(&c, "scouting/multicast/enabled"), true);
        assert_eq!(get(&c, "scouting/gossip/enabled"), true);
        assert_eq!(
            get(&c, "listen/endpoints"),
            serde_json::json!(["tcp/127.0.0.1:7999"])
        );

        // A file that does not mention them: still off, still peer, still loopback.
        let c = with_file(r#"{ transport: { unicast: { max_links: 1 } } }"#, "");
        assert_eq!(get(&c, "mode"), "peer");
        assert_eq!(get(&c, "scouting/multicast/enabled"), false);
        assert_eq!(get(&c, "scouting/gossip/enabled"), false);
        assert_eq!(
            get(&c, "listen/endpoints"),
            serde_json::json!([DEFAULT_LISTEN])
        );

        // The command line wins over the file's endpoints.
        let c = with_file(
            r#"{ listen: { endpoints: ["tcp/127.0.0.1:7999"] } }"#,
            "--listen tcp/127.0.0.1:7998",
        );
        assert_eq!(
            get(&c, "listen/endpoints"),
            serde_json::json!(["tcp/127.0.0.1:7998"])
        );
    }

    #[test]
    fn keys() {
        let k = Keys::new("r-2_b").unwrap();
        assert_eq!(k.plan, "spatula/r-2_b/plan");
        assert_eq!(k.state, "spatula/r-2_b/state");
        assert_eq!(k.alive, "spatula/r-2_b/alive");
        assert_eq!(k.goal_refused, "spatula/r-2_b/goal_refused");
        for bad in ["", "a/b", "a*", "ä", &"x".repeat(65)] {
            assert!(matches!(Keys::new(bad), Err(BridgeError::BadRobot(_))));
        }
    }
}
