//! The `status` cell of a record (a map point, a branch, a stability summary): a typed verdict,
//! with its reason where the verdict carries one, written as the text the records have always
//! held (`verified`, `invalid: zeta_bar must be > 0`). Code decides on the [`Verdict`]; the text
//! exists only in files.

use crate::roots::Status;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// What a record says of its point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Verdict {
    /// The root computation proved every root of its region ([`Status::Verified`]).
    Verified,
    /// The roots found do not add up to the count ([`Status::CountMismatch`]).
    CountMismatch,
    /// Some root has no certified enclosure ([`Status::Unenclosed`]).
    Unenclosed,
    /// The count itself could not be certified ([`Status::NotConverged`]).
    NotConverged,
    /// A resonator law's design: the designed pair the rightmost roots, every other root left of
    /// the axis.
    Resonator,
    /// A law's design with a root right of the axis.
    Unstable,
    /// The difference operator of a neutral loop is not strongly stable.
    NotStronglyStable,
    /// No delay branch of the design is stable.
    NoStableBranch,
    /// The spectrum could not be certified.
    NotCertified,
    /// The analysis of the point succeeded (analyses without a root certificate).
    Ok,
    /// The sampled loop's answer is within the rounding of its polynomial roots.
    Uncertain,
    /// The point is not a valid input (the reason says which bound).
    Invalid,
    /// The analysis of the point failed (the reason says how).
    Error,
    /// The compensation of a sampled implementation did not converge to 1e-8 per s.
    CompensationNotConverged,
    /// A sweep point whose analysis failed (its `error` cell says why).
    Failed,
}

impl Verdict {
    /// Every verdict, for parsing.
    pub const ALL: [Verdict; 15] = [
        Self::Verified,
        Self::CountMismatch,
        Self::Unenclosed,
        Self::NotConverged,
        Self::Resonator,
        Self::Unstable,
        Self::NotStronglyStable,
        Self::NoStableBranch,
        Self::NotCertified,
        Self::Ok,
        Self::Uncertain,
        Self::Invalid,
        Self::Error,
        Self::CompensationNotConverged,
        Self::Failed,
    ];

    /// The name written in files.
    pub const fn name(self) -> &'static str {
        match self {
            Self::Verified => "verified",
            Self::CountMismatch => "count_mismatch",
            Self::Unenclosed => "unenclosed",
            Self::NotConverged => "not_converged",
            Self::Resonator => "resonator",
            Self::Unstable => "unstable",
            Self::NotStronglyStable => "not_strongly_stable",
            Self::NoStableBranch => "no_stable_branch",
            Self::NotCertified => "not_certified",
            Self::Ok => "ok",
            Self::Uncertain => "uncertain",
            Self::Invalid => "invalid",
            Self::Error => "error",
            // the text the implementation study has always written
            Self::CompensationNotConverged => "compensation not converged to 1e-8 per s",
            Self::Failed => "failed",
        }
    }
}

/// A record's status: a [`Verdict`] and, for some, the reason (`name: reason` in files).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct RecordStatus {
    verdict: Verdict,
    reason: Option<String>,
}

impl RecordStatus {
    /// The verdict alone.
    pub fn new(verdict: Verdict) -> Self {
        Self {
            verdict,
            reason: None,
        }
    }

    /// The verdict with its reason.
    pub fn with_reason(verdict: Verdict, reason: impl fmt::Display) -> Self {
        Self {
            verdict,
            reason: Some(reason.to_string()),
        }
    }

    /// `invalid: why`.
    pub fn invalid(why: impl fmt::Display) -> Self {
        Self::with_reason(Verdict::Invalid, why)
    }

    /// The verdict.
    pub fn verdict(&self) -> Verdict {
        self.verdict
    }

    /// The reason, if the verdict carries one.
    pub fn reason(&self) -> Option<&str> {
        self.reason.as_deref()
    }

    /// Whether the verdict is `v`.
    pub fn is(&self, v: Verdict) -> bool {
        self.verdict == v
    }
}

impl From<&Status> for RecordStatus {
    /// The root computation's verdict, without its details (the record has columns for them).
    fn from(s: &Status) -> Self {
        Self::new(match s {
            Status::Verified => Verdict::Verified,
            Status::CountMismatch { .. } => Verdict::CountMismatch,
            Status::Unenclosed { .. } => Verdict::Unenclosed,
            Status::NotConverged { .. } => Verdict::NotConverged,
        })
    }
}

impl fmt::Display for RecordStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.reason {
            None => f.write_str(self.verdict.name()),
            Some(r) => write!(f, "{}: {r}", self.verdict.name()),
        }
    }
}

/// A status text that names no verdict.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown status '{0}'")]
pub struct UnknownStatus(pub String);

impl FromStr for RecordStatus {
    type Err = UnknownStatus;

    /// `name` or `name: reason`, as [`Display`](fmt::Display) writes it.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let find = |name: &str| Verdict::ALL.into_iter().find(|v| v.name() == name);
        if let Some(v) = find(text) {
            return Ok(Self::new(v));
        }
        match text.split_once(": ") {
            Some((name, reason)) => find(name)
                .map(|v| Self::with_reason(v, reason))
                .ok_or_else(|| UnknownStatus(text.to_string())),
            None => Err(UnknownStatus(text.to_string())),
        }
    }
}

impl Serialize for RecordStatus {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for RecordStatus {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The texts the records held before they were typed, byte for byte.
    #[test]
    fn writes_the_texts_records_have_always_held() {
        let cases = [
            (RecordStatus::new(Verdict::Verified), "verified"),
            (
                RecordStatus::from(&Status::CountMismatch {
                    expected: 3,
                    found: 2,
                }),
                "count_mismatch",
            ),
            (
                RecordStatus::from(&Status::Unenclosed { roots: 1 }),
                "unenclosed",
            ),
            (
                RecordStatus::from(&Status::NotConverged { reason: "x".into() }),
                "not_converged",
            ),
            (
                RecordStatus::invalid("zeta_bar must be > 0"),
                "invalid: zeta_bar must be > 0",
            ),
            (
                RecordStatus::with_reason(Verdict::Uncertain, "a root within 1e-12 of |z| = 1"),
                "uncertain: a root within 1e-12 of |z| = 1",
            ),
            (
                RecordStatus::new(Verdict::CompensationNotConverged),
                "compensation not converged to 1e-8 per s",
            ),
            (RecordStatus::new(Verdict::Ok), "ok"),
        ];
        for (status, text) in cases {
            assert_eq!(status.to_string(), text);
            assert_eq!(
                serde_json::to_string(&status).unwrap(),
                format!("\"{text}\"")
            );
            assert_eq!(text.parse::<RecordStatus>().unwrap(), status);
        }
    }

    /// Every verdict reads back from its name, with and without a reason; other text is refused.
    #[test]
    fn every_verdict_round_trips() {
        for v in Verdict::ALL {
            let plain = RecordStatus::new(v);
            assert_eq!(plain.to_string().parse::<RecordStatus>().unwrap(), plain);
            let why = RecordStatus::with_reason(v, "a: b");
            assert_eq!(why.to_string().parse::<RecordStatus>().unwrap(), why);
        }
        assert!("verifed".parse::<RecordStatus>().is_err());
        assert!("".parse::<RecordStatus>().is_err());
        assert!(serde_json::from_str::<RecordStatus>("\"nope: x\"").is_err());
    }
}
