//! # spatula-core
//!
//! The reasoning core of Spatula, a planner for robots that reasons about space, time,
//! resources and causality together (Mansouri & Pecora, ICRA 2014). No I/O, no IPC.
//!
//! A brief overview of the principal types:
//!
//! - [`lang::read`] turns `.spl` sources into a checked [`model::Program`] (errors carry file,
//!   line, column and the span's length, and a "did you mean" hint for a misspelt name:
//!   [`lang::LangError`]);
//! - [`temporal::sparse::SparseStn`], the simple temporal network every reasoner shares:
//!   bounds propagated from each new edge, memory linear in what is posted, pairwise
//!   distances answered from the bounds, witness solutions, remembered answers or a bounded
//!   search, and trail undo to any [`temporal::sparse::Checkpoint`] ([`temporal::stn::Stn`],
//!   all pairs kept, serves the world model's small networks and as a second reference in
//!   tests); [`temporal::allen`] reduces Allen's relations (with bounds, and convex sets) to
//!   them;
//! - [`spatial::layout::Layout`], the ARA+ network of one bounded support (one STN per axis, a
//!   place per concept), with [`spatial::repair`] (which objects to re-place) and
//!   [`spatial::placement`] (the most-centred placement);
//! - [`check::check`], what `spatula check` reports;
//! - [`plan::plan`], the planner: a [`plan::Report`] with an [`plan::Outcome`] (a
//!   [`plan::Plan`], infeasible with a reason, or timeout) and search statistics;
//! - [`world::World`], the world model a robot process replans from.
//!
//! One plan, from text to actions:
//!
//! ```
//! use spatula_core::lang::{read, Source};
//! use spatula_core::plan::{plan, Options, Outcome};
//!
//! let domain = Source::new("g5.spl", include_str!("../../examples/domains/g5.spl"));
//! let layout = Source::new("layout-right.spl", include_str!("../../examples/domains/layout-right.spl"));
//! let problem = Source::new("exp1.spl", include_str!("../../examples/domains/exp1.spl"));
//! let program = read(&[domain, layout, problem]).expect("the example files are valid");
//!
//! let report = plan(&program, &Options::default());
//! let Outcome::Plan(p) = report.outcome else { panic!("experiment 1 has a plan") };
//! let steps: Vec<String> = p.actions.iter().map(|a| format!("{}({})", a.name, a.args.join(", "))).collect();
//! assert_eq!(steps.first().map(String::as_str), Some("place(cup1, tray1)"));
//! assert_eq!(steps.last().map(String::as_str), Some("place(cup1, table1)"));
//! ```

#![warn(missing_docs)]

pub mod budget;
pub mod check;
pub mod explain;
pub use spatula_lang as lang;
pub use spatula_lang::model;
pub mod plan;
pub mod scene;
pub mod spatial;
pub mod temporal;
pub mod world;
