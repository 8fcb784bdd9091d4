//! What a pose job says when its inputs break its contract.

/// A job's inputs that break its contract: the job wrote nothing.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PoseError {
    /// An input or output holds fewer joints (or tracks) than the job needs.
    #[error("{job}: {what} holds {got} entries, needs at least {needed}")]
    TooShort {
        /// The job.
        job: &'static str,
        /// Which input or output.
        what: &'static str,
        /// How many the job needs.
        needed: usize,
        /// How many there are.
        got: usize,
    },
    /// An IK chain whose joints do not descend from one another as the job needs.
    #[error("{job}: joint {joint} does not descend from joint {ancestor}")]
    NotAChain {
        /// The job.
        job: &'static str,
        /// The joint that should descend.
        joint: usize,
        /// The joint it should descend from.
        ancestor: usize,
    },
    /// A joint's parent does not come before it (or is itself).
    #[error("{job}: joint {joint}'s parent {parent} does not come before it")]
    ParentNotBefore {
        /// The job.
        job: &'static str,
        /// The joint.
        joint: usize,
        /// Its parent.
        parent: usize,
    },
}

/// Checks a job's size contract: `got >= needed`.
#[inline]
pub(crate) fn require(
    job: &'static str,
    what: &'static str,
    needed: usize,
    got: usize,
) -> Result<(), PoseError> {
    if got >= needed {
        Ok(())
    } else {
        Err(PoseError::TooShort {
            job,
            what,
            needed,
            got,
        })
    }
}

/// Checks that every one of `indices` (joints or tracks a job is told to visit) is below
/// `len`: `what` holds `len` entries and needs one past the largest.
#[inline]
pub(crate) fn require_below(
    job: &'static str,
    what: &'static str,
    indices: impl IntoIterator<Item = u32>,
    len: usize,
) -> Result<(), PoseError> {
    let past = indices.into_iter().map(|i| i as usize + 1).max();
    require(job, what, past.unwrap_or(0), len)
}
