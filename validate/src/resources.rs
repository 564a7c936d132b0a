//! Resources: at no instant does the use of a resource instance (`arm`, `located(fork1)`)
//! exceed its capacity. Intervals are half-open in effect: two that meet do not overlap, and one
//! of no length overlaps nothing. Sums are in `i128`, so no amount can wrap.

use std::collections::BTreeMap;

use crate::ctx::Ctx;
use crate::violation::Violation;

/// One use: amount, scheduled interval, and who.
struct Use {
    amount: i64,
    at: (i64, i64),
    who: String,
}

/// The capacity of the instance a key names (`located(fork1)`), if it names one.
fn capacity(cx: &Ctx, key: &str) -> Option<i64> {
    let (name, args) = match key.split_once('(') {
        Some((name, rest)) => {
            let inner = rest.strip_suffix(')')?;
            let args: Vec<&str> = inner.split(',').map(str::trim).collect();
            (name, args)
        }
        None => (key, Vec::new()),
    };
    let r = cx.program.resources.iter().find(|r| r.name == name)?;
    let known = args.iter().all(|a| cx.program.object(a).is_some());
    (r.arity == args.len() && known).then_some(r.capacity)
}

/// Checks every resource instance at every instant a use starts.
pub fn check(cx: &mut Ctx) {
    let mut by_key: BTreeMap<String, Vec<Use>> = BTreeMap::new();
    let users = cx
        .doc
        .actions
        .iter()
        .map(|a| (a.text(), &a.uses, a.at))
        .chain(cx.doc.fluents.iter().map(|f| (f.text(), &f.uses, f.at)));
    let mut out = Vec::new();
    for (who, uses, at) in users {
        for (key, amount) in uses {
            by_key.entry(key.clone()).or_default().push(Use {
                amount: *amount,
                at,
                who: who.clone(),
            });
        }
    }
    for (key, uses) in &by_key {
        let Some(cap) = capacity(cx, key) else {
            for u in uses {
                out.push(Violation::UnknownResource {
                    item: u.who.clone(),
                    resource: key.clone(),
                });
            }
            continue;
        };
        let mut starts: Vec<i64> = uses
            .iter()
            .filter(|u| u.at.0 < u.at.1)
            .map(|u| u.at.0)
            .collect();
        starts.sort_unstable();
        starts.dedup();
        for t in starts {
            let now: Vec<&Use> = uses.iter().filter(|u| u.at.0 <= t && t < u.at.1).collect();
            // A negative amount frees nothing.
            let load: i128 = now.iter().map(|u| i128::from(u.amount.max(0))).sum();
            if load > i128::from(cap) {
                out.push(Violation::OverCapacity {
                    resource: key.clone(),
                    time: t,
                    load,
                    capacity: cap,
                    users: now.iter().map(|u| u.who.clone()).collect(),
                });
                break;
            }
        }
    }
    cx.out.extend(out);
}
