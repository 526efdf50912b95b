//! One module per subcommand.

pub mod design;
pub mod paper;
pub mod qp;
pub mod roots;
