//! The graded submission in each output format, one file each (JSON is the report's own serde
//! form).

mod gradescope;
mod prairielearn;
mod text;

pub use gradescope::gradescope;
pub use prairielearn::prairielearn;
pub use text::text;
