//! What the bridge is asked to do: the command line ([`parse_args`]), the Zenoh session's
//! configuration ([`zenoh_config`]) and the key expressions ([`Keys`]).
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

use crate::error::{ArgsError, BridgeError};

/// The iceoryx2 prefix when none is given: the one `spatula serve` uses by default.
pub const DEFAULT_PREFIX: &str = "spatula_";

/// The robot name when none is given: the one `spatula serve` uses by default.
pub const DEFAULT_ROBOT: &str = "robot";

/// Where the bridge listens when neither the command line nor a config file says: loopback
/// only, Zenoh's usual port.
pub const DEFAULT_LISTEN: &str = "tcp/127.0.0.1:7447";

/// Observations forwarded per second at most, by default.
pub const DEFAULT_MAX_OBSERVATION_HZ: f64 = 5.0;

/// Printed on `--help` and after a usage error.
pub const USAGE: &str = "usage:
  spatula-bridge FILE... [--robot NAME] [--prefix P]
                 [--listen ENDPOINT]... [--connect ENDPOINT]... [--config FILE.json5]
                 [--max-observation-hz HZ] [--allow-goals]

Forwards the planner's plan, status, observations and feedback (iceoryx2, robot NAME, prefix P)
to Zenoh as JSON under spatula/NAME/{plan,status,observation,feedback}; answers queries on
spatula/NAME/state; declares the liveliness token spatula/NAME/alive. FILE... are the domain
files the planner serves (their fingerprint checks every message).

  --robot NAME              robot name (default robot)
  --prefix P                iceoryx2 prefix (default spatula_)
  --listen ENDPOINT         Zenoh endpoint to listen on, repeatable (default tcp/127.0.0.1:7447,
                            none when connecting); tcp/0.0.0.0:7447 listens on every interface
  --connect ENDPOINT        Zenoh endpoint to connect to, repeatable (e.g. tcp/10.0.0.5:7447)
  --config FILE             Zenoh JSON5 config file (the only way to turn scouting on)
  --max-observation-hz HZ   forward at most HZ observations per second, the latest (default 5,
                            0 = all)
  --allow-goals             accept goals on spatula/NAME/goal (off: the bridge is read-only)

exit status: 0 stopped by SIGINT/SIGTERM, 1 failure, 2 bad input";

/// How to run the bridge.
#[derive(Clone, Debug, PartialEq)]
pub struct BridgeConfig {
    /// The domain files, in order (as `spatula serve` reads them).
    pub files: Vec<String>,
    /// The robot's name: iceoryx2 services and Zenoh keys are `spatula/<robot>/...`.
    pub robot: String,
    /// The iceoryx2 prefix of the robot's processes.
    pub prefix: String,
    /// Zenoh endpoints to listen on (`--listen`); see the [module docs](self).
    pub listen: Vec<String>,
    /// Zenoh endpoints to connect to (`--connect`).
    pub connect: Vec<String>,
    /// A Zenoh configuration file (`--config`).
    pub config_file: Option<PathBuf>,
    /// Observations forwarded per second at most, keeping the latest; `0` forwards all.
    pub max_observation_hz: f64,
    /// Whether goals received on `spatula/<robot>/goal` are handed to the planner.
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

/// What the command line asks for.
#[derive(Clone, Debug, PartialEq)]
pub enum Parsed {
    /// `--help`.
    Help,
    /// Run the bridge.
    Run(BridgeConfig),
}

/// Reads the command line (without the program name).
///
/// # Errors
/// [`ArgsError`] naming the option at fault.
pub fn parse_args(argv: &[String]) -> Result<Parsed, ArgsError> {
    let mut files = Vec::new();
    let mut c = BridgeConfig::new(Vec::new());
    let mut it = argv.iter();
    while let Some(a) = it.next() {
        let mut value =
            |name: &'static str| it.next().cloned().ok_or(ArgsError::MissingValue(name));
        match a.as_str() {
            "--help" | "-h" => return Ok(Parsed::Help),
            "--robot" => c.robot = value("--robot")?,
            "--prefix" => c.prefix = value("--prefix")?,
            "--listen" => c.listen.push(value("--listen")?),
            "--connect" => c.connect.push(value("--connect")?),
            "--config" => c.config_file = Some(PathBuf::from(value("--config")?)),
            "--max-observation-hz" => {
                let v = value("--max-observation-hz")?;
                c.max_observation_hz = match v.parse::<f64>() {
                    Ok(hz) if hz.is_finite() && hz >= 0.0 => hz,
                    _ => {
                        return Err(ArgsError::BadValue {
                            option: "--max-observation-hz",
                            expected: "a number of observations per second >= 0",
                            found: v,
                        })
                    }
                };
            }
            "--allow-goals" => c.allow_goals = true,
            other if other.starts_with("--") => {
                return Err(ArgsError::UnknownOption(other.to_string()))
            }
            file => files.push(file.to_string()),
        }
    }
    if files.is_empty() {
        return Err(ArgsError::NoFiles);
    }
    c.files = files;
    Ok(Parsed::Run(c))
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
    let mut c = match &bridge.config_file {
        Some(path) => {
            zenoh::Config::from_file(path).map_err(|source| BridgeError::ZenohConfig {
                what: path.display().to_string(),
                source,
            })?
        }
        None => zenoh::Config::default(),
    };
    let from_file = bridge.config_file.is_some();
    if !from_file || is_default(&c, "mode") {
        insert(&mut c, "mode", r#""peer""#)?;
    }
    for key in ["scouting/multicast/enabled", "scouting/gossip/enabled"] {
        if !from_file || c.get_json(key).map_or(true, |v| v == "null") {
            insert(&mut c, key, "false")?;
        }
    }
    let list = |v: &[String]| serde_json::Value::from(v.to_vec()).to_string();
    if !bridge.connect.is_empty() {
        insert(&mut c, "connect/endpoints", &list(&bridge.connect))?;
    }
    let connects = !is_empty_list(&c, "connect/endpoints");
    if !bridge.listen.is_empty() {
        insert(&mut c, "listen/endpoints", &list(&bridge.listen))?;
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

    fn args(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_string).collect()
    }

    fn run(s: &str) -> BridgeConfig {
        match parse_args(&args(s)) {
            Ok(Parsed::Run(c)) => c,
            other => panic!("{other:?}"),
        }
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

        assert_eq!(parse_args(&args("--help")), Ok(Parsed::Help));
        assert_eq!(parse_args(&args("--robot r")), Err(ArgsError::NoFiles));
        assert_eq!(
            parse_args(&args("d.spl --robot")),
            Err(ArgsError::MissingValue("--robot"))
        );
        assert_eq!(
            parse_args(&args("d.spl --goals")),
            Err(ArgsError::UnknownOption("--goals".into()))
        );
        for bad in ["-1", "nan", "fast"] {
            assert!(matches!(
                parse_args(&args(&format!("d.spl --max-observation-hz {bad}"))),
                Err(ArgsError::BadValue { .. })
            ));
        }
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
        for bad in ["", "a/b", "a*", "ä", &"x".repeat(65)] {
            assert!(matches!(Keys::new(bad), Err(BridgeError::BadRobot(_))));
        }
    }
}
