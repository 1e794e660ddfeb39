//! The scalar the formalism is written over: `f64` for the numeric engine, [`Sym`] (a node of
//! the expression graph) for the generator. One implementation of the recursions serves both,
//! so the two cannot drift apart.
use crate::symbolic::Sym;
use std::ops::{Add, Div, Mul, Neg, Sub};

pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    fn from_f64(x: f64) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    fn tan(self) -> Self;
    fn asin(self) -> Self;
    fn acos(self) -> Self;
    fn atan(self) -> Self;
    fn atan2(self, x: Self) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn powf(self, e: Self) -> Self;
    fn min(self, o: Self) -> Self;
    fn max(self, o: Self) -> Self;
    fn zero() -> Self {
        Self::from_f64(0.0)
    }
    fn one() -> Self {
        Self::from_f64(1.0)
    }
}

impl Real for f64 {
    fn from_f64(x: f64) -> Self {
        x
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
    fn tan(self) -> Self {
        f64::tan(self)
    }
    fn asin(self) -> Self {
        f64::asin(self)
    }
    fn acos(self) -> Self {
        f64::acos(self)
    }
    fn atan(self) -> Self {
        f64::atan(self)
    }
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn abs(self) -> Self {
        f64::abs(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn ln(self) -> Self {
        f64::ln(self)
    }
    fn powf(self, e: Self) -> Self {
        f64::powf(self, e)
    }
    fn min(self, o: Self) -> Self {
        f64::min(self, o)
    }
    fn max(self, o: Self) -> Self {
        f64::max(self, o)
    }
}

impl Real for Sym {
    fn from_f64(x: f64) -> Self {
        Sym::constant(x)
    }
    fn sin(self) -> Self {
        Sym::sin(self)
    }
    fn cos(self) -> Self {
        Sym::cos(self)
    }
    fn tan(self) -> Self {
        Sym::func(crate::symbolic::Fn1::Tan, self)
    }
    fn asin(self) -> Self {
        Sym::func(crate::symbolic::Fn1::Asin, self)
    }
    fn acos(self) -> Self {
        Sym::func(crate::symbolic::Fn1::Acos, self)
    }
    fn atan(self) -> Self {
        Sym::func(crate::symbolic::Fn1::Atan, self)
    }
    fn atan2(self, x: Self) -> Self {
        Sym::func2(crate::symbolic::Fn2::Atan2, self, x)
    }
    fn sqrt(self) -> Self {
        Sym::sqrt(self)
    }
    fn abs(self) -> Self {
        Sym::func(crate::symbolic::Fn1::Abs, self)
    }
    fn exp(self) -> Self {
        Sym::func(crate::symbolic::Fn1::Exp, self)
    }
    fn ln(self) -> Self {
        Sym::func(crate::symbolic::Fn1::Ln, self)
    }
    fn powf(self, e: Self) -> Self {
        Sym::powf(self, e)
    }
    fn min(self, o: Self) -> Self {
        Sym::func2(crate::symbolic::Fn2::Min, self, o)
    }
    fn max(self, o: Self) -> Self {
        Sym::func2(crate::symbolic::Fn2::Max, self, o)
    }
}
