//! The linear algebra the solver needs and nalgebra does not give in the
//! form it needs: the banded track matrices with their Cholesky factor, and
//! the small dense contact system; and the banded solves of several runs at
//! once, lane by lane.

pub mod banded;
pub mod complex_banded;
pub mod dense;
pub mod lanes;
pub mod spans;
