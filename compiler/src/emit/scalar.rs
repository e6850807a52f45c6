//! The floating-point type of the generated code (issue 15): `f64` (the default) or `f32` for
//! single-precision FPUs. Everything the emitter writes that depends on it is decided here: the
//! type name, the facade, the literals and the run-time tolerances.
//!
//! The graph and the passes work in `f64` whatever the scalar (so `iqv stats` counts the same
//! operations for both); only the printing differs. An `f32` constant is the nearest `f32` of
//! the folded `f64` value, printed as the shortest decimal that parses back to it: rounded once,
//! at generation time, where printing the `f64`'s decimal would make rustc round a second time.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// The scalar of the generated functions.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub enum Scalar {
    /// Single precision: `SVector<f32, N>`, `impl Dynamics<N, f32>`, `codegen_f32` facade.
    F32,
    /// Double precision (the default).
    #[default]
    F64,
}

impl Scalar {
    /// `"f32"` or `"f64"`, as in `--scalar`.
    pub fn name(self) -> &'static str {
        match self {
            Scalar::F32 => "f32",
            Scalar::F64 => "f64",
        }
    }

    /// The Rust type.
    pub fn ty(self) -> TokenStream {
        match self {
            Scalar::F32 => quote!(f32),
            Scalar::F64 => quote!(f64),
        }
    }

    /// The trait arguments after the dimensions: none for `f64` (the traits' default, so the
    /// `f64` output is unchanged), `, f32` otherwise (`Dynamics<6, f32>`).
    pub fn trait_arg(self) -> TokenStream {
        match self {
            Scalar::F32 => quote!(, f32),
            Scalar::F64 => quote!(),
        }
    }

    /// The `use` line of the runtime facade.
    pub fn facade(self) -> TokenStream {
        match self {
            Scalar::F32 => quote!(
                use ::iqv_runtime::codegen_f32::*;
            ),
            Scalar::F64 => quote!(
                use ::iqv_runtime::codegen::*;
            ),
        }
    }

    /// The relative determinant below which a reduced map reports a dead point: about 1000 ε
    /// of `f32` (its `1e-9` for `f64` is 4.5 million ε, a margin `f32` cannot have).
    pub fn det_tol(self) -> f64 {
        match self {
            Scalar::F32 => 1e-4,
            Scalar::F64 => 1e-9,
        }
    }

    /// The pivot test of the emitted forward dynamics and `M⁻¹`, `true` where the pivot `v` is
    /// invalid: for `f64` not positive (or not finite), as the factorization kernels test; for
    /// `f32` also subnormal. A subnormal `f32` pivot has lost digits of its own, and its
    /// reciprocal (ABA divides by it) overflows below `2.9e-38`; in `f64` the same happens
    /// only for pivots 10²⁷⁰ times smaller, far below any mass matrix.
    pub fn pivot_fails(self, v: TokenStream) -> TokenStream {
        match self {
            Scalar::F32 => quote!(!(#v >= f32::MIN_POSITIVE && #v.is_finite())),
            Scalar::F64 => quote!(!(#v > 0.0 && #v.is_finite())),
        }
    }

    /// [`Scalar::pivot_fails`] of a constant pivot, decided on the value this scalar stores
    /// (the nearest `f32`), and that value as the error's `f64` field stores it.
    pub fn constant_pivot(self, v: f64) -> (bool, f64) {
        match self {
            Scalar::F32 => {
                let r = f64::from(to_f32(v));
                (!(r >= f64::from(f32::MIN_POSITIVE) && r.is_finite()), r)
            }
            Scalar::F64 => (!(v > 0.0 && v.is_finite()), v),
        }
    }

    /// `x` of this scalar as the `f64` error fields store it: `x` itself, or `f64::from(x)`.
    pub fn wide(self, x: TokenStream) -> TokenStream {
        match self {
            Scalar::F32 => quote!(f64::from(#x)),
            Scalar::F64 => x,
        }
    }

    /// A literal of `v` in this scalar, unsuffixed (it takes its operands' type) and parsing
    /// back exactly: `{:?}` prints the shortest such decimal (`1.0`, `1e-20`). A non-finite
    /// value never gets here (`checks::f32_range` rejects an `f32` overflow first).
    pub fn float(self, v: f64) -> TokenStream {
        let text = match self {
            Scalar::F64 => format!("{:?}", v.abs()),
            Scalar::F32 => format!("{:?}", to_f32(v).abs()),
        };
        let lit: Literal = text
            .parse()
            .unwrap_or_else(|_| panic!("internal compiler error: float literal {text}"));
        if v < 0.0 {
            quote!(-#lit)
        } else {
            quote!(#lit)
        }
    }
}

impl std::str::FromStr for Scalar {
    type Err = String;
    fn from_str(s: &str) -> Result<Scalar, String> {
        match s {
            "f32" => Ok(Scalar::F32),
            "f64" => Ok(Scalar::F64),
            _ => Err(format!("unknown scalar `{s}`: expected `f32` or `f64`")),
        }
    }
}

impl std::fmt::Display for Scalar {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The nearest `f32` (ties to even; beyond `f32::MAX` it is infinite).
#[allow(clippy::cast_possible_truncation)]
pub fn to_f32(v: f64) -> f32 {
    v as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(s: Scalar, v: f64) -> String {
        s.float(v).to_string().replace(' ', "")
    }

    #[test]
    fn f64_literals_are_the_shortest_f64_decimal() {
        assert_eq!(text(Scalar::F64, 0.1), "0.1");
        assert_eq!(text(Scalar::F64, -9.81), "-9.81");
        assert_eq!(text(Scalar::F64, 1.0 / 3.0), "0.3333333333333333");
        assert_eq!(text(Scalar::F64, 1e-20), "1e-20");
    }

    #[test]
    fn f32_literals_are_the_nearest_f32_printed_shortest() {
        assert_eq!(text(Scalar::F32, 0.1), "0.1");
        assert_eq!(text(Scalar::F32, -9.81), "-9.81");
        assert_eq!(text(Scalar::F32, 1.0 / 3.0), "0.33333334");
        assert_eq!(text(Scalar::F32, std::f64::consts::PI), "3.1415927");
        assert_eq!(text(Scalar::F32, 1e-20), "1e-20");
        // Every printed literal parses back (as rustc parses it) to the nearest f32.
        for v in [0.1, 1.0 / 3.0, 2.0f64.sqrt(), 1e30, 1.5e-40, 123456.789] {
            let t = text(Scalar::F32, v);
            assert_eq!(t.parse::<f32>().unwrap(), to_f32(v), "{v:e}: {t}");
        }
    }

    /// Rounding once, ties to even, from the folded `f64` value.
    #[test]
    fn f32_literals_are_rounded_once() {
        // 1 + 2⁻²⁴ is the midpoint between 1 and 1 + 2⁻²³ (ties to even: 1); one f64 ulp above
        // it the nearest f32 is 1 + 2⁻²³.
        let mid = 1.0 + 2f64.powi(-24);
        let above = f64::from_bits(mid.to_bits() + 1);
        assert_eq!(to_f32(above), 1.0 + f32::EPSILON);
        assert_eq!(text(Scalar::F32, above), "1.0000001");
        assert_eq!(text(Scalar::F32, mid), "1.0");
        // The double-rounding trap: the midpoint's shortest f64 decimal lies just above it, so
        // printing that and letting rustc round it to f32 would give 1 + 2⁻²³, not 1.
        assert_eq!(format!("{mid:?}"), "1.0000000596046448");
        assert_eq!(
            "1.0000000596046448".parse::<f32>().unwrap(),
            1.0 + f32::EPSILON
        );
        assert_eq!(to_f32(mid), 1.0);
    }

    #[test]
    fn pivot_tests_follow_the_scalar() {
        let v = quote!(v);
        let t = |s: Scalar| s.pivot_fails(v.clone()).to_string().replace(' ', "");
        assert_eq!(t(Scalar::F64), "!(v>0.0&&v.is_finite())");
        assert_eq!(t(Scalar::F32), "!(v>=f32::MIN_POSITIVE&&v.is_finite())");
        // 1e-40 is a positive f64 but a subnormal f32; 1e-46 rounds to f32 zero.
        assert_eq!(Scalar::F64.constant_pivot(1e-40), (false, 1e-40));
        let (fails, r) = Scalar::F32.constant_pivot(1e-40);
        assert!(fails && r > 0.0 && r < 1.0e-39, "{r:e}");
        assert_eq!(Scalar::F32.constant_pivot(1e-46), (true, 0.0));
        assert_eq!(Scalar::F32.constant_pivot(0.25), (false, 0.25));
        assert_eq!(Scalar::F32.constant_pivot(0.1), (false, f64::from(0.1f32)));
        for s in [Scalar::F32, Scalar::F64] {
            assert!(s.constant_pivot(0.0).0 && s.constant_pivot(-1.0).0);
            assert!(s.constant_pivot(f64::NAN).0 && s.constant_pivot(f64::INFINITY).0);
        }
    }

    #[test]
    fn scalar_names_parse() {
        assert_eq!("f32".parse::<Scalar>(), Ok(Scalar::F32));
        assert_eq!("f64".parse::<Scalar>(), Ok(Scalar::F64));
        assert!("double"
            .parse::<Scalar>()
            .unwrap_err()
            .contains("`f32` or `f64`"));
        assert_eq!(Scalar::default(), Scalar::F64);
    }
}
