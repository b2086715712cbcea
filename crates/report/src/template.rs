//! Markdown templates: a report's prose kept as a file, with `{{name}}` placeholders that
//! the code fills from the results. Filling is strict both ways: a placeholder without a
//! value, or a value no placeholder takes, is an error, so a template and its code cannot
//! drift apart unnoticed. A value is inserted as it is, never read for placeholders.
//!
//! A filled template is a Markdown block, to be placed between blank lines: its file's
//! final newline ends the file, not the block.

/// A template that does not match its values.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum TemplateError {
    #[error("template {template}: no value for the placeholder {{{{{name}}}}}")]
    Unfilled { template: String, name: String },
    #[error("template {template}: the value {name} has no placeholder")]
    Unknown { template: String, name: String },
    #[error("template {template}: the value {name} is given twice")]
    Twice { template: String, name: String },
    #[error("template {template}: a placeholder at byte {at} is not `{{{{name}}}}` with a name of a-z, 0-9 and _")]
    Malformed { template: String, at: usize },
}

/// A template's text, named for its errors.
#[derive(Clone, Copy, Debug)]
pub struct Template {
    pub name: &'static str,
    pub text: &'static str,
}

impl Template {
    /// The text with every placeholder replaced by its value.
    pub fn fill(&self, values: &[(&str, String)]) -> Result<String, TemplateError> {
        let template = || self.name.to_string();
        for (i, (name, _)) in values.iter().enumerate() {
            if values[..i].iter().any(|(n, _)| n == name) {
                return Err(TemplateError::Twice {
                    template: template(),
                    name: name.to_string(),
                });
            }
        }
        let text = self.text.strip_suffix('\n').unwrap_or(self.text);
        let mut used = vec![false; values.len()];
        let mut out = String::with_capacity(text.len());
        let mut rest = text;
        while let Some(start) = rest.find("{{") {
            out += &rest[..start];
            let at = text.len() - rest.len() + start;
            let malformed = || TemplateError::Malformed {
                template: template(),
                at,
            };
            let after = &rest[start + 2..];
            let end = after.find("}}").ok_or_else(malformed)?;
            let name = &after[..end];
            let valid = |c: char| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_';
            if name.is_empty() || !name.chars().all(valid) {
                return Err(malformed());
            }
            let i = values.iter().position(|(n, _)| *n == name).ok_or_else(|| {
                TemplateError::Unfilled {
                    template: template(),
                    name: name.to_string(),
                }
            })?;
            used[i] = true;
            out += &values[i].1;
            rest = &after[end + 2..];
        }
        out += rest;
        match values.iter().zip(&used).find(|(_, used)| !**used) {
            Some(((name, _), _)) => Err(TemplateError::Unknown {
                template: template(),
                name: name.to_string(),
            }),
            None => Ok(out),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: Template = Template {
        name: "t.md",
        text: "# {{title}}\n\n{{n}} runs; {{n}} again, {braces} kept.\n",
    };

    fn values(pairs: &[(&'static str, &str)]) -> Vec<(&'static str, String)> {
        pairs.iter().map(|(k, v)| (*k, v.to_string())).collect()
    }

    #[test]
    fn every_placeholder_takes_its_value_as_it_is() {
        let filled = T
            .fill(&values(&[("title", "A {{n}}"), ("n", "3")]))
            .unwrap();
        assert_eq!(filled, "# A {{n}}\n\n3 runs; 3 again, {braces} kept.");
        let plain = Template {
            name: "plain.md",
            text: "no placeholder",
        };
        assert_eq!(plain.fill(&[]).unwrap(), "no placeholder");
    }

    #[test]
    fn a_placeholder_without_a_value_is_an_error() {
        let e = T.fill(&values(&[("title", "A")])).unwrap_err();
        assert_eq!(
            e,
            TemplateError::Unfilled {
                template: "t.md".into(),
                name: "n".into()
            }
        );
        assert_eq!(
            e.to_string(),
            "template t.md: no value for the placeholder {{n}}"
        );
    }

    #[test]
    fn a_value_without_a_placeholder_is_an_error() {
        let e = T
            .fill(&values(&[("title", "A"), ("n", "3"), ("runs", "4")]))
            .unwrap_err();
        assert_eq!(
            e,
            TemplateError::Unknown {
                template: "t.md".into(),
                name: "runs".into()
            }
        );
    }

    #[test]
    fn a_value_given_twice_is_an_error() {
        let e = T
            .fill(&values(&[("title", "A"), ("n", "3"), ("n", "4")]))
            .unwrap_err();
        assert!(matches!(e, TemplateError::Twice { name, .. } if name == "n"));
    }

    #[test]
    fn a_malformed_placeholder_is_an_error_with_its_place() {
        for (text, at) in [
            ("ok {{n}} then {{n", 14),
            ("{{}}", 0),
            ("a {{Name}}", 2),
            ("a {{ n }}", 2),
        ] {
            let t = Template { name: "m.md", text };
            let e = t.fill(&values(&[("n", "3")])).unwrap_err();
            assert_eq!(
                e,
                TemplateError::Malformed {
                    template: "m.md".into(),
                    at
                },
                "{text}"
            );
        }
    }
}
