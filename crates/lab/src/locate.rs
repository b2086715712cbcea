//! The key at a place in a TOML text, from the tokens of toml's own lexer: the table the
//! last header before the place opens, and the key whose statement (its key, `=`, and value,
//! over as many lines as the value takes) holds the place, or the table alone if no
//! statement does. It works on a text that does not parse, where no document tree exists:
//! a syntax error's place still names its key.

use crate::error::KeyPath;
use std::collections::HashMap;
use toml_parser::lexer::{Token, TokenKind};
use toml_parser::Source;

/// The key at byte `offset` of `text`; between statements (a comment, a blank line), the
/// table open there.
pub(crate) fn key_at(text: &str, offset: usize) -> KeyPath {
    let source = Source::new(text);
    let tokens = source.lex().into_vec();
    let mut walk = Walk {
        text,
        tokens: &tokens,
        at: 0,
    };
    let mut table = KeyPath::root();
    // How many `[[array]]` headers of each path came before: the index of the next.
    let mut arrays: HashMap<Vec<String>, usize> = HashMap::new();
    while let Some(start) = walk.statement_start() {
        if start > offset {
            return table;
        }
        if walk.kind() == TokenKind::LeftSquareBracket {
            let array = walk.peek(1) == Some(TokenKind::LeftSquareBracket);
            walk.at += 1 + usize::from(array);
            let keys = walk.keys();
            let end = walk.line_end(0);
            table = KeyPath::root();
            for k in &keys {
                table = table.key(k.clone());
            }
            if array {
                let next = arrays.entry(keys).or_default();
                table = table.index(*next);
                *next += 1;
            }
            if (start..=end).contains(&offset) {
                return table;
            }
        } else {
            let keys = walk.keys();
            let end = walk.line_end(0);
            if (start..=end).contains(&offset) {
                return keys.into_iter().fold(table, KeyPath::key);
            }
        }
    }
    table
}

/// A cursor over the tokens.
struct Walk<'a> {
    text: &'a str,
    tokens: &'a [Token],
    at: usize,
}

impl Walk<'_> {
    fn kind(&self) -> TokenKind {
        self.tokens.get(self.at).map_or(TokenKind::Eof, Token::kind)
    }

    fn peek(&self, ahead: usize) -> Option<TokenKind> {
        self.tokens.get(self.at + ahead).map(Token::kind)
    }

    fn skip(&mut self, kinds: &[TokenKind]) {
        while kinds.contains(&self.kind()) {
            self.at += 1;
        }
    }

    /// Past blank lines and comments to the next statement, and where it starts.
    fn statement_start(&mut self) -> Option<usize> {
        use TokenKind::*;
        self.skip(&[Whitespace, Comment, Newline]);
        let token = self.tokens.get(self.at)?;
        (token.kind() != Eof).then(|| token.span().start())
    }

    /// The dotted key that starts here (`a.b`, `"quoted".c`), stopping at `=`, `]`, or
    /// whatever else follows it; the cursor is left there.
    fn keys(&mut self) -> Vec<String> {
        use TokenKind::*;
        let mut keys = Vec::new();
        loop {
            self.skip(&[Whitespace]);
            let Some(token) = self.tokens.get(self.at) else {
                return keys;
            };
            let raw = &self.text[token.span().start()..token.span().end()];
            match token.kind() {
                Atom => keys.push(raw.to_string()),
                BasicString | LiteralString => keys.push(raw[1..raw.len() - 1].to_string()),
                _ => return keys,
            }
            self.at += 1;
            self.skip(&[Whitespace]);
            if self.kind() != Dot {
                return keys;
            }
            self.at += 1;
        }
    }

    /// To the end of the statement (a newline outside brackets, or the end of the text),
    /// and where it ends.
    fn line_end(&mut self, mut depth: usize) -> usize {
        use TokenKind::*;
        let mut end = self.text.len();
        while let Some(token) = self.tokens.get(self.at) {
            match token.kind() {
                LeftSquareBracket | LeftCurlyBracket => depth += 1,
                RightSquareBracket | RightCurlyBracket => depth = depth.saturating_sub(1),
                Newline if depth == 0 => {
                    end = token.span().start();
                    self.at += 1;
                    return end;
                }
                Eof => return end,
                _ => {}
            }
            end = token.span().end();
            self.at += 1;
        }
        end
    }
}
