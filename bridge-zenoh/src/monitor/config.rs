//! What the monitor is asked to do: its command line ([`MonitorConfig`]).
//!
//! The Zenoh session is configured by the bridge's own rules
//! ([`crate::config::session_config`]): peer mode, multicast and gossip scouting off,
//! only the endpoints given. With `--connect` alone the monitor listens nowhere.

use std::net::SocketAddr;
use std::path::PathBuf;

use crate::config::Endpoints;

/// Where the page is served when `--http` is not given: loopback only.
pub const DEFAULT_HTTP: &str = "127.0.0.1:8080";

const ABOUT: &str = "Shows every robot whose spatula-bridge it reaches over Zenoh (liveliness \
tokens spatula/*/alive) on a live web page: tables, plan, progress and planner status.";

/// How to run the monitor: its command line (`spatula-monitor --help`).
#[derive(Clone, Debug, PartialEq, clap::Parser)]
#[command(name = "spatula-monitor", version, about = ABOUT)]
pub struct MonitorConfig {
    /// Zenoh endpoints to connect to (the bridges' `--listen`).
    #[arg(
        long,
        value_name = "ENDPOINT",
        help = "Zenoh endpoint to connect to (a bridge's --listen), repeatable, e.g. \
                tcp/127.0.0.1:7447"
    )]
    pub connect: Vec<String>,
    /// Zenoh endpoints to listen on, for bridges that connect to the monitor.
    #[arg(
        long,
        value_name = "ENDPOINT",
        help = "Zenoh endpoint to listen on for bridges started with --connect, repeatable"
    )]
    pub listen: Vec<String>,
    /// A Zenoh configuration file, read as the bridge reads its own.
    #[arg(
        long = "config",
        value_name = "FILE.json5",
        help = "Zenoh JSON5 config file (the only way to turn scouting on)"
    )]
    pub config_file: Option<PathBuf>,
    /// Where to serve the page.
    #[arg(long, value_name = "ADDR:PORT", default_value = DEFAULT_HTTP,
          help = "Serve the page on ADDR:PORT (loopback unless --http-any)")]
    pub http: SocketAddr,
    /// Allow an `--http` address that is not loopback.
    #[arg(
        long,
        help = "Allow a non-loopback --http address (anyone who reaches it sees the robots)"
    )]
    pub http_any: bool,
    /// Whether the page may send goals (the bridge must have `--allow-goals` too).
    #[arg(
        long,
        help = "Let the page send goals to spatula/NAME/goal [default: off, read-only]"
    )]
    pub allow_goals: bool,
    /// Domain units per metre of the placements (as `spatula sim perception` assumes).
    #[arg(long, value_name = "U", default_value_t = 100.0,
          value_parser = positive,
          help = "Domain units per metre, to draw the plan's placements with the observations")]
    pub units_per_metre: f64,
}

fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err("expected a finite number above 0".into()),
    }
}

impl MonitorConfig {
    /// The Zenoh endpoints, for [`crate::config::session_config`].
    pub fn endpoints(&self) -> Endpoints<'_> {
        Endpoints {
            listen: &self.listen,
            connect: &self.connect,
            config_file: self.config_file.as_deref(),
        }
    }

    /// Whether the page may be served on `--http`: a loopback address, or `--http-any`.
    pub fn http_allowed(&self) -> bool {
        self.http.ip().is_loopback() || self.http_any
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    fn parse(s: &str) -> Result<MonitorConfig, clap::Error> {
        MonitorConfig::try_parse_from(
            std::iter::once("spatula-monitor").chain(s.split_whitespace()),
        )
    }

    #[test]
    fn command_line() {
        let c = parse("--connect tcp/127.0.0.1:1 --connect tcp/127.0.0.1:2 --http 127.0.0.1:9")
            .unwrap();
        assert_eq!(c.connect, ["tcp/127.0.0.1:1", "tcp/127.0.0.1:2"]);
        assert_eq!(c.http.port(), 9);
        assert!(c.http_allowed() && !c.allow_goals);
        let d = parse("").unwrap();
        assert_eq!(d.http.to_string(), DEFAULT_HTTP);
        assert!(parse("--http nowhere").is_err());
        assert!(parse("--units-per-metre 0").is_err());
    }

    #[test]
    fn non_loopback_needs_http_any() {
        assert!(!parse("--http 0.0.0.0:8080").unwrap().http_allowed());
        assert!(parse("--http 0.0.0.0:8080 --http-any")
            .unwrap()
            .http_allowed());
        assert!(parse("--http [::1]:8080").unwrap().http_allowed());
    }

    #[test]
    fn zenoh_session_never_scouts_and_connecting_listens_nowhere() {
        let c = parse("--connect tcp/127.0.0.1:7447").unwrap();
        let z = crate::config::session_config(&c.endpoints()).unwrap();
        let get = |k: &str| z.get_json(k).unwrap().replace(char::is_whitespace, "");
        assert_eq!(get("scouting/multicast/enabled"), "false");
        assert_eq!(get("scouting/gossip/enabled"), "false");
        assert_eq!(get("listen/endpoints"), "[]");
        assert_eq!(get("connect/endpoints"), r#"["tcp/127.0.0.1:7447"]"#);
    }
}
