//! Arrays in and out: float64 in C order, checked for shape and for NaN or infinity.

use numpy::{
    AllowTypeChange, PyArray1, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyMemoryError, PyOverflowError, PyTypeError, PyValueError};
use pyo3::prelude::*;

/// Any array-like of numbers as float64 values in C order, with its shape. A small
/// C-ordered float64 array is copied out at once; anything else is read element by element
/// in C order, after numpy converted it if it had to.
pub struct Floats {
    pub values: Vec<f64>,
    pub shape: Vec<usize>,
}

/// Arrays up to this many values take the fast path (a control loop's vectors).
const FAST: usize = 4096;

impl<'a, 'py> FromPyObject<'a, 'py> for Floats {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        // One copy and no borrow to track. (`to_vec` copies memory order, which is C order
        // only for a C-ordered array.)
        if let Ok(a) = ob.cast::<PyArrayDyn<f64>>() {
            if a.is_c_contiguous() && a.len() <= FAST {
                if let Ok(values) = a.to_vec() {
                    let shape = a.shape().to_vec();
                    return Ok(Self { values, shape });
                }
            }
        }
        // numpy's "could not convert" and "too large" are the argument's kind: as a
        // TypeError, PyO3 names the argument in the message.
        let a: PyArrayLikeDyn<'py, f64, AllowTypeChange> = ob.extract().map_err(|e: PyErr| {
            let py = ob.py();
            if e.is_instance_of::<PyValueError>(py) || e.is_instance_of::<PyOverflowError>(py) {
                PyTypeError::new_err(e.value(py).to_string())
            } else {
                e
            }
        })?;
        // A broadcast view is small in memory and may be huge in values: a failed allocation
        // is Python's MemoryError, not an abort.
        let mut values = filled(0, 0.0)?;
        values
            .try_reserve_exact(a.len())
            .map_err(|_| too_large(a.len()))?;
        match a.as_slice() {
            // C order in memory: one copy. (`as_slice` gives memory order, so not for others.)
            Ok(slice) if a.is_c_contiguous() => values.extend_from_slice(slice),
            _ => values.extend(a.as_array().iter().copied()),
        }
        Ok(Self {
            values,
            shape: a.shape().to_vec(),
        })
    }
}

fn too_large(len: usize) -> PyErr {
    PyMemoryError::new_err(format!("cannot allocate {len} values"))
}

/// `len` copies of `value`, or Python's MemoryError when they do not fit.
pub fn filled<T: Clone>(len: usize, value: T) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| too_large(len))?;
    v.resize(len, value);
    Ok(v)
}

impl Floats {
    pub fn ndim(&self) -> usize {
        self.shape.len()
    }
}

pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The values of a one-dimensional array (its length and finiteness are the caller's to
/// check).
pub fn vector<'a>(name: &str, a: &'a Floats) -> PyResult<&'a [f64]> {
    if a.ndim() != 1 {
        return Err(value_error(format!(
            "{name} must be a vector, got shape {}",
            shape_text(&a.shape)
        )));
    }
    Ok(&a.values)
}

/// Rejects NaN and infinity, naming the first such element by its index in `shape`.
pub fn check_finite(name: &str, values: &[f64], shape: &[usize]) -> PyResult<()> {
    let Some(k) = values.iter().position(|v| !v.is_finite()) else {
        return Ok(());
    };
    if shape.is_empty() {
        return Err(value_error(format!(
            "{name} is {}: it must be finite",
            values[k]
        )));
    }
    let mut index = vec![0; shape.len()];
    let mut rest = k;
    for (i, &n) in shape.iter().enumerate().rev() {
        index[i] = rest % n.max(1);
        rest /= n.max(1);
    }
    let at = index
        .iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    Err(value_error(format!(
        "{name}[{at}] is {}: every value must be finite",
        values[k]
    )))
}

/// A shape as Python prints it.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// One vector of a fixed width, or a batch of them, one per row.
pub struct Batch<'a> {
    pub values: &'a [f64],
    /// `None` for one vector, the number of rows for a batch.
    pub rows: Option<usize>,
}

impl Batch<'_> {
    /// The number of vectors.
    pub fn len(&self) -> usize {
        self.rows.unwrap_or(1)
    }
}

/// `a` as one vector of `width` values, `(width,)`, or a batch `(N, width)`, all finite.
pub fn batch<'a>(name: &str, a: &'a Floats, width: usize) -> PyResult<Batch<'a>> {
    let shape = a.shape.as_slice();
    let rows = match *shape {
        [n] if n == width => None,
        [rows, n] if n == width => Some(rows),
        _ => {
            return Err(value_error(format!(
                "{name} must have shape ({width},) or (N, {width}), got {}",
                shape_text(shape)
            )))
        }
    };
    check_finite(name, &a.values, shape)?;
    Ok(Batch {
        values: &a.values,
        rows,
    })
}

/// The batches of one call agree: all one vector, or all the same number of rows.
pub fn same_rows(batches: &[(&str, &Batch)]) -> PyResult<Option<usize>> {
    let (first, b0) = batches[0];
    for &(name, b) in &batches[1..] {
        if b.rows != b0.rows {
            let describe = |b: &Batch| match b.rows {
                None => "one vector".to_string(),
                Some(n) => format!("a batch of {n}"),
            };
            return Err(value_error(format!(
                "{first} is {} and {name} is {}: give both as one vector or both as batches of the same length",
                describe(b0),
                describe(b)
            )));
        }
    }
    Ok(b0.rows)
}

/// A float64 array for Python, or the error that stopped it.
pub type ArrayResult<'py> = PyResult<Bound<'py, PyAny>>;

/// A float64 array of `shape` holding `values` in C order.
pub fn array<'py>(py: Python<'py>, values: Vec<f64>, shape: &[usize]) -> ArrayResult<'py> {
    let a = PyArray1::from_vec(py, values);
    match shape {
        [_] => Ok(a.into_any()),
        _ => Ok(a.reshape(shape.to_vec())?.into_any()),
    }
}

/// The shape of a call's result: `item` per vector, with the batch's rows first.
pub fn result_shape(rows: Option<usize>, item: &[usize]) -> Vec<usize> {
    rows.into_iter().chain(item.iter().copied()).collect()
}
