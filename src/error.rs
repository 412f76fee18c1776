//! What kind of failure an error is, and what would mend it: every public
//! error type of safecell says both, so that a caller acts on the kind (the
//! command line maps it to its exit status) without taking the error apart.
//!
//! | kind | meaning | `safecell` exits |
//! |---|---|---|
//! | [`ErrorKind::Usage`] | the call itself is wrong: a malformed or contradictory argument | 2 |
//! | [`ErrorKind::Environment`] | the machine lacks something: a graphics adapter, a display, a free output folder | 2 |
//! | [`ErrorKind::Input`] | a file given is wrong: a scenario, a robot, a trace, a shard | 1 |
//! | [`ErrorKind::Output`] | a result could not be written | 1 |

use std::fmt;

/// The kind of a failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The call is wrong (an argument, or arguments that contradict each
    /// other).
    Usage,
    /// An input file or value is wrong.
    Input,
    /// The machine lacks what the work needs.
    Environment,
    /// A result could not be written.
    Output,
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ErrorKind::Usage => "usage",
            ErrorKind::Input => "input",
            ErrorKind::Environment => "environment",
            ErrorKind::Output => "output",
        })
    }
}

/// What the caller can do about a failure, in safecell's terms; a user
/// interface says it in its own (the command line names its options).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Remedy {
    /// Run without rendering: the trace, summary and plots need no
    /// graphics adapter.
    RunWithoutRendering,
    /// Continue the interrupted sweep in that folder.
    ResumeSweep,
}

/// An error that knows its kind.
pub trait Kind {
    /// The kind of this failure.
    fn kind(&self) -> ErrorKind;

    /// What would mend it, when safecell knows.
    fn remedy(&self) -> Option<Remedy> {
        None
    }
}
