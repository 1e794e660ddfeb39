//! One deserializer for the values a TOML file gives as a number or a string (and, for some,
//! an array or a table): the spec's scalars and parameters, and the sweep file's settings. Each
//! such type says what it makes of a [`Literal`] (and of an array or a table, if it takes
//! one); [`deserialize`] does the rest.

use serde::Deserializer;
use serde::de::{self, MapAccess, SeqAccess, Unexpected, Visitor};
use std::fmt;
use std::marker::PhantomData;

/// A number or a string as the file gives it.
#[derive(Debug, Clone, PartialEq)]
pub enum Literal {
    Integer(i64),
    Float(f64),
    Text(String),
}

impl Literal {
    /// The value as a number, if it is one (a string is not parsed).
    pub fn number(&self) -> Option<f64> {
        match self {
            Literal::Integer(i) => Some(*i as f64),
            Literal::Float(x) => Some(*x),
            Literal::Text(_) => None,
        }
    }
    /// What was found, for serde's "invalid type" error of a type that does not take it.
    pub fn unexpected(&self) -> Unexpected<'_> {
        match self {
            Literal::Integer(i) => Unexpected::Signed(*i),
            Literal::Float(x) => Unexpected::Float(*x),
            Literal::Text(t) => Unexpected::Str(t),
        }
    }
}

/// A type read from a number or a string, and optionally from an array or a table.
pub trait FromLiteral: Sized {
    /// What the file should hold there (serde's "invalid type: ..., expected ...").
    const EXPECTING: &'static str;
    fn from_literal<E: de::Error>(literal: Literal) -> Result<Self, E>;
    fn from_seq<'de, A: SeqAccess<'de>>(_seq: A) -> Result<Self, A::Error> {
        Err(de::Error::invalid_type(Unexpected::Seq, &Self::EXPECTING))
    }
    fn from_map<'de, A: MapAccess<'de>>(_map: A) -> Result<Self, A::Error> {
        Err(de::Error::invalid_type(Unexpected::Map, &Self::EXPECTING))
    }
}

/// `T` from whatever the file holds (for a type's `Deserialize::deserialize`).
pub fn deserialize<'de, T: FromLiteral, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    d.deserialize_any(LiteralVisitor::<T>(PhantomData))
}

struct LiteralVisitor<T>(PhantomData<T>);

impl<'de, T: FromLiteral> Visitor<'de> for LiteralVisitor<T> {
    type Value = T;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(T::EXPECTING)
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<T, E> {
        T::from_literal(Literal::Integer(v))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<T, E> {
        match i64::try_from(v) {
            Ok(i) => T::from_literal(Literal::Integer(i)),
            Err(_) => T::from_literal(Literal::Float(v as f64)),
        }
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<T, E> {
        T::from_literal(Literal::Float(v))
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<T, E> {
        T::from_literal(Literal::Text(v.to_string()))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<T, A::Error> {
        T::from_seq(seq)
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        T::from_map(map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    /// Numbers as text, arrays joined: every path of the visitor.
    #[derive(Debug, PartialEq)]
    struct Probe(String);

    impl FromLiteral for Probe {
        const EXPECTING: &'static str = "a number, a string or an array of strings";
        fn from_literal<E: de::Error>(l: Literal) -> Result<Self, E> {
            Ok(Probe(match l {
                Literal::Integer(i) => format!("i{i}"),
                Literal::Float(x) => format!("f{x}"),
                Literal::Text(t) => format!("t{t}"),
            }))
        }
        fn from_seq<'de, A: SeqAccess<'de>>(mut seq: A) -> Result<Self, A::Error> {
            let mut parts = Vec::new();
            while let Some(p) = seq.next_element::<String>()? {
                parts.push(p);
            }
            Ok(Probe(parts.join("+")))
        }
    }

    impl<'de> Deserialize<'de> for Probe {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Probe, D::Error> {
            deserialize(d)
        }
    }

    #[derive(Deserialize)]
    struct Doc {
        v: Probe,
    }

    fn read(text: &str) -> Result<Probe, String> {
        toml::from_str::<Doc>(text)
            .map(|d| d.v)
            .map_err(|e| e.message().to_string())
    }

    #[test]
    fn each_kind_of_value_reaches_its_method() {
        assert_eq!(read("v = 3"), Ok(Probe("i3".into())));
        assert_eq!(read("v = -2.5"), Ok(Probe("f-2.5".into())));
        assert_eq!(read("v = inf"), Ok(Probe("finf".into())));
        assert_eq!(read("v = \"x\""), Ok(Probe("tx".into())));
        assert_eq!(read("v = [\"a\", \"b\"]"), Ok(Probe("a+b".into())));
        assert_eq!(Literal::Integer(4).number(), Some(4.0));
        assert_eq!(Literal::Text("4".into()).number(), None);
    }

    #[test]
    fn a_table_where_none_is_taken_says_what_was_expected() {
        let e = read("v = { a = 1 }").unwrap_err();
        assert!(
            e.contains("invalid type: map")
                && e.contains("a number, a string or an array of strings"),
            "{e}"
        );
    }
}
