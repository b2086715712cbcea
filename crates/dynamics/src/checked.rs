//! The algorithms with their argument lengths checked, returning [`SizeError`] instead of
//! panicking. The unchecked functions only check in debug builds.

use crate::{Data, Model, SizeError};
use nalgebra::{DMatrix, DVector};

fn expect(what: &'static str, got: usize, expected: usize) -> Result<(), SizeError> {
    if got == expected {
        Ok(())
    } else {
        Err(SizeError {
            what,
            expected,
            got,
        })
    }
}

/// `data` made for `model`, then every named argument `nv` long, in order.
fn check(model: &Model, data: &Data, args: &[(&'static str, &[f64])]) -> Result<(), SizeError> {
    expect("data (nv)", data.nv(), model.nv())?;
    args.iter()
        .try_for_each(|&(what, x)| expect(what, x.len(), model.nv()))
}

/// `checked!(name(q, v, ...) -> Output)`: `name` checking `data` and each argument (the
/// error names the argument), then calling `crate::name`.
macro_rules! checked {
    ($($name:ident($($arg:ident),+) -> $out:ty;)+) => {$(
        #[doc = concat!("[`", stringify!($name), "`](crate::", stringify!($name), ") with the")]
        /// lengths of `data` and of every argument checked.
        pub fn $name<'a>(
            model: &Model,
            data: &'a mut Data,
            $($arg: &[f64],)+
        ) -> Result<&'a $out, SizeError> {
            check(model, data, &[$((stringify!($arg), $arg)),+])?;
            Ok(crate::$name(model, data, $($arg),+))
        }
    )+};
}

checked! {
    rnea(q, v, a) -> DVector<f64>;
    crba(q) -> DMatrix<f64>;
    aba(q, v, tau) -> DVector<f64>;
    gravity_torque(q) -> DVector<f64>;
    coriolis(q, v) -> DVector<f64>;
    bias(q, v) -> DVector<f64>;
}
