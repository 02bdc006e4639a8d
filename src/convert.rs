//! Conversions between the library's faer matrices and the other Rust matrix crates, behind
//! features: `nalgebra` (`to_nalgebra`, `from_nalgebra`) and `ndarray` (`to_ndarray`,
//! `from_ndarray`). Each copies element by element (O(rows·cols), no unsafe layout
//! assumptions), works for any `Copy` element (`f64`, `num_complex::Complex64`) and keeps the
//! shape, including empty matrices.
//!
//! ```
//! # #[cfg(all(feature = "nalgebra", feature = "ndarray"))] {
//! use faer::Mat;
//! use hydrorotor::convert::{from_nalgebra, from_ndarray, to_nalgebra, to_ndarray};
//! let m = Mat::from_fn(2, 3, |i, j| (10 * i + j) as f64);
//! let n = to_nalgebra(m.as_ref());
//! assert_eq!(n[(1, 2)], 12.0);
//! let a = to_ndarray(m.as_ref());
//! assert_eq!(a[[1, 2]], 12.0);
//! assert_eq!(from_nalgebra(&n), m);
//! assert_eq!(from_ndarray(a.view()), m);
//! # }
//! ```

#[cfg(any(feature = "nalgebra", feature = "ndarray"))]
use faer::{Mat, MatRef};

/// A faer matrix as a nalgebra `DMatrix` (feature `nalgebra`).
#[cfg(feature = "nalgebra")]
pub fn to_nalgebra<T: nalgebra::Scalar + Copy>(m: MatRef<'_, T>) -> nalgebra::DMatrix<T> {
    nalgebra::DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// A nalgebra matrix (any storage) as a faer `Mat` (feature `nalgebra`).
#[cfg(feature = "nalgebra")]
pub fn from_nalgebra<T, R, C, S>(m: &nalgebra::Matrix<T, R, C, S>) -> Mat<T>
where
    T: nalgebra::Scalar + Copy,
    R: nalgebra::Dim,
    C: nalgebra::Dim,
    S: nalgebra::RawStorage<T, R, C>,
{
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// A faer matrix as an ndarray `Array2` in standard (row-major) layout (feature `ndarray`).
#[cfg(feature = "ndarray")]
pub fn to_ndarray<T: Copy>(m: MatRef<'_, T>) -> ndarray::Array2<T> {
    ndarray::Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)])
}

/// An ndarray 2-D view (any strides, e.g. a transposed or sliced view) as a faer `Mat`
/// (feature `ndarray`).
#[cfg(feature = "ndarray")]
pub fn from_ndarray<T: Copy>(a: ndarray::ArrayView2<'_, T>) -> Mat<T> {
    let (r, c) = a.dim();
    Mat::from_fn(r, c, |i, j| a[[i, j]])
}

#[cfg(test)]
mod tests {
    #[allow(unused_imports)]
    use super::*;

    #[cfg(feature = "nalgebra")]
    #[test]
    fn nalgebra_round_trip_keeps_every_element_and_shape() {
        use num_complex::Complex64;
        let m = Mat::from_fn(3, 5, |i, j| Complex64::new(i as f64 - 1.5, j as f64 * 0.25));
        let n = to_nalgebra(m.as_ref());
        assert_eq!((n.nrows(), n.ncols()), (3, 5));
        for i in 0..3 {
            for j in 0..5 {
                assert_eq!(n[(i, j)], m[(i, j)]);
            }
        }
        assert_eq!(from_nalgebra(&n), m);
        // A fixed-size nalgebra matrix and a transposed view of a faer matrix.
        let f = nalgebra::Matrix2x3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
        let g = from_nalgebra(&f);
        assert_eq!(g[(1, 0)], 4.0);
        assert_eq!(to_nalgebra(g.transpose()), f.transpose());
        let e: Mat<f64> = Mat::zeros(0, 4);
        assert_eq!(to_nalgebra(e.as_ref()).shape(), (0, 4));
    }

    #[cfg(feature = "ndarray")]
    #[test]
    fn ndarray_round_trip_and_strided_views() {
        let m = Mat::from_fn(4, 2, |i, j| (i * 7 + j) as f64);
        let a = to_ndarray(m.as_ref());
        assert!(a.is_standard_layout());
        assert_eq!(a.dim(), (4, 2));
        assert_eq!(a[[3, 1]], 22.0);
        assert_eq!(from_ndarray(a.view()), m);
        // A transposed (column-major) view converts by index, not by memory order.
        let t = from_ndarray(a.t());
        assert_eq!((t.nrows(), t.ncols()), (2, 4));
        assert_eq!(t[(1, 3)], 22.0);
        let e = ndarray::Array2::<f64>::zeros((0, 3));
        assert_eq!(from_ndarray(e.view()).ncols(), 3);
    }
}
