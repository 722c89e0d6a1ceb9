//! Output fields read by index (see [`Column`]).

/// The values of one output field, one per point, read by index: a slice, or a view of the
/// kernel's arrays through the order of the output, so that a snapshot of any size is written
/// (CSV, VTK, pictures) without a copy of its fields.
pub trait Column {
    /// Number of values.
    fn len(&self) -> usize;
    /// Value `i` (`i < len()`).
    fn at(&self, i: usize) -> f64;
    /// No values.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Column for [f64] {
    fn len(&self) -> usize {
        <[f64]>::len(self)
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

impl Column for Vec<f64> {
    fn len(&self) -> usize {
        <[f64]>::len(self)
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

impl<const N: usize> Column for [f64; N] {
    fn len(&self) -> usize {
        N
    }
    fn at(&self, i: usize) -> f64 {
        self[i]
    }
}

/// `len` values computed by a function of the index.
pub struct Indexed<F>(pub usize, pub F);

impl<F: Fn(usize) -> f64> Column for Indexed<F> {
    fn len(&self) -> usize {
        self.0
    }
    fn at(&self, i: usize) -> f64 {
        (self.1)(i)
    }
}
