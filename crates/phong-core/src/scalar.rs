//! The lighting equation in f32, one vertex at a time: the same code as the f64
//! [`crate::reference`] (see [`crate::equation`]) at single precision, without the batch
//! evaluator's blocking, vectorisation, fast `pow` or fallbacks. The speed-against-error
//! report measures it as the straightforward single-precision implementation.

crate::equation::lighting_equation!(
    f32,
    Vec3,
    Vec4,
    std::convert::identity,
    std::convert::identity
);
