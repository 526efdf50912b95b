//! One module per subcommand.

pub mod boundary;
pub mod chart;
pub mod check;
pub mod design;
pub mod figures;
pub mod hinf;
pub mod identify;
pub mod map;
pub mod margin;
pub mod optimise;
pub mod paper;
pub mod qp;
pub mod roots;
pub mod sensitivity;
pub mod simulate;
pub mod stability;
pub mod sweep;
