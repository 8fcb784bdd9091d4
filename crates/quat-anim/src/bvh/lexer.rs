//! The BVH lexer: words and numbers with their line and column, and errors that name them.

use super::{BvhError, BvhErrorKind};
use crate::math::Vec3;

/// A word of the file with where it starts.
#[derive(Clone, Copy)]
pub(super) struct Token<'a> {
    pub(super) text: &'a str,
    pub(super) line: usize,
    pub(super) column: usize,
}

/// Splits the hierarchy into words, tracking line and column (CR counts as white space).
pub(super) struct Lexer<'a> {
    /// What is left to read: the motion section reads its lines straight from here.
    pub(super) rest: &'a str,
    pub(super) line: usize,
    pub(super) column: usize,
}

impl<'a> Lexer<'a> {
    pub(super) fn new(text: &'a str) -> Self {
        Self {
            rest: text,
            line: 1,
            column: 1,
        }
    }

    pub(super) fn skip_space(&mut self) {
        while let Some(c) = self.rest.chars().next() {
            if !c.is_whitespace() {
                break;
            }
            if c == '\n' {
                self.line += 1;
                self.column = 1;
            } else {
                self.column += 1;
            }
            self.rest = &self.rest[c.len_utf8()..];
        }
    }

    pub(super) fn next(&mut self) -> Option<Token<'a>> {
        self.skip_space();
        if self.rest.is_empty() {
            return None;
        }
        let end = self
            .rest
            .find(char::is_whitespace)
            .unwrap_or(self.rest.len());
        let token = Token {
            text: &self.rest[..end],
            line: self.line,
            column: self.column,
        };
        self.column += self.rest[..end].chars().count();
        self.rest = &self.rest[end..];
        Some(token)
    }

    pub(super) fn error_here(&self, kind: BvhErrorKind) -> BvhError {
        BvhError {
            line: self.line,
            column: self.column,
            kind,
        }
    }

    pub(super) fn expect_token(&mut self, expected: &'static str) -> Result<Token<'a>, BvhError> {
        self.next()
            .ok_or_else(|| self.error_here(BvhErrorKind::UnexpectedEnd { expected }))
    }

    pub(super) fn expect_word(&mut self, word: &'static str) -> Result<Token<'a>, BvhError> {
        let token = self.expect_token(word)?;
        if token.text == word {
            Ok(token)
        } else {
            Err(expected_at(token, word))
        }
    }

    pub(super) fn number(&mut self, expected: &'static str) -> Result<f32, BvhError> {
        let token = self.expect_token(expected)?;
        parse_number(token.text)
            .ok_or_else(|| at(token, BvhErrorKind::BadNumber(token.text.to_owned())))
    }

    pub(super) fn vec3(&mut self) -> Result<Vec3, BvhError> {
        Ok(Vec3::new(
            self.number("an x offset")?,
            self.number("a y offset")?,
            self.number("a z offset")?,
        ))
    }

    /// The next token as a count (a whole number), or an error expecting `expected`.
    pub(super) fn count(&mut self, expected: &'static str) -> Result<(usize, Token<'a>), BvhError> {
        let token = self.expect_token(expected)?;
        let count = token
            .text
            .parse()
            .map_err(|_| expected_at(token, expected))?;
        Ok((count, token))
    }
}

pub(super) fn at(token: Token<'_>, kind: BvhErrorKind) -> BvhError {
    BvhError {
        line: token.line,
        column: token.column,
        kind,
    }
}

/// The located error for `token` standing where `expected` should: the one form every
/// "expected X, found Y" of the parser takes.
pub(super) fn expected_at(token: Token<'_>, expected: &'static str) -> BvhError {
    at(
        token,
        BvhErrorKind::Expected {
            expected,
            found: token.text.to_owned(),
        },
    )
}

/// A finite decimal number: `.0083333`, `-1e-3` and the like.
pub(super) fn parse_number(text: &str) -> Option<f32> {
    text.parse::<f32>().ok().filter(|v| v.is_finite())
}
