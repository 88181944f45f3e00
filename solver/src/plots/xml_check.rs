//! A small XML well-formedness check for the SVG tests: balanced, properly nested
//! elements with quoted, unique attributes, valid entity references, one root.

fn check_entities(text: &str) -> Result<(), String> {
    let mut rest = text;
    while let Some(at) = rest.find('&') {
        let after = &rest[at + 1..];
        let end = after.find(';').ok_or_else(|| format!("unterminated entity in {text:?}"))?;
        let name = &after[..end];
        let valid = matches!(name, "amp" | "lt" | "gt" | "quot" | "apos")
            || name.strip_prefix("#x").is_some_and(|h| !h.is_empty() && h.chars().all(|c| c.is_ascii_hexdigit()))
            || name.strip_prefix('#').is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()));
        if !valid {
            return Err(format!("unknown entity &{name};"));
        }
        rest = &after[end + 1..];
    }
    Ok(())
}

/// Parses the inside of a start tag (`name attr="v" …`), returning the name.
fn start_tag(inside: &str) -> Result<&str, String> {
    let name_end = inside.find(|c: char| c.is_whitespace()).unwrap_or(inside.len());
    let name = &inside[..name_end];
    if name.is_empty() || !name.chars().all(|c| c.is_alphanumeric() || "-_:.".contains(c)) {
        return Err(format!("bad element name {name:?}"));
    }
    let mut rest = inside[name_end..].trim_start();
    let mut seen = Vec::new();
    while !rest.is_empty() {
        let eq = rest.find('=').ok_or_else(|| format!("attribute without value in <{name}>"))?;
        let attribute = rest[..eq].trim();
        if attribute.is_empty() || attribute.contains(char::is_whitespace) || seen.contains(&attribute) {
            return Err(format!("bad or repeated attribute {attribute:?} in <{name}>"));
        }
        seen.push(attribute);
        let value_part = rest[eq + 1..].trim_start();
        let quote = value_part.chars().next().filter(|&c| c == '"' || c == '\'');
        let quote = quote.ok_or_else(|| format!("unquoted attribute {attribute} in <{name}>"))?;
        let close = value_part[1..].find(quote).ok_or_else(|| format!("unclosed attribute {attribute}"))?;
        let value = &value_part[1..1 + close];
        if value.contains('<') {
            return Err(format!("'<' in attribute {attribute}"));
        }
        check_entities(value)?;
        rest = value_part[close + 2..].trim_start();
    }
    Ok(name)
}

/// `Ok` if `text` is a well-formed XML document.
pub(super) fn well_formed(text: &str) -> Result<(), String> {
    let mut open: Vec<&str> = Vec::new();
    let mut roots = 0;
    let mut rest = text;
    while !rest.is_empty() {
        let Some(at) = rest.find('<') else {
            if !rest.trim().is_empty() {
                return Err("text after the root element".into());
            }
            break;
        };
        let text_part = &rest[..at];
        check_entities(text_part)?;
        if open.is_empty() && !text_part.trim().is_empty() {
            return Err("text outside the root element".into());
        }
        let tag = &rest[at..];
        let (skip, close_marker) = if tag.starts_with("<?") {
            (2, "?>")
        } else if tag.starts_with("<!--") {
            (4, "-->")
        } else {
            (1, ">")
        };
        let end = tag[skip..].find(close_marker).ok_or("unterminated tag")? + skip;
        let inside = &tag[skip..end];
        rest = &tag[end + close_marker.len()..];
        if skip > 1 {
            continue;
        }
        if let Some(name) = inside.strip_prefix('/') {
            match open.pop() {
                Some(top) if top == name.trim() => {}
                top => return Err(format!("</{}> closes {top:?}", name.trim())),
            }
        } else {
            let (inside, empty) = match inside.strip_suffix('/') {
                Some(inner) => (inner, true),
                None => (inside, false),
            };
            if open.is_empty() {
                roots += 1;
            }
            let name = start_tag(inside.trim_end())?;
            if !empty {
                open.push(name);
            }
        }
    }
    match (open.last(), roots) {
        (Some(name), _) => Err(format!("<{name}> is never closed")),
        (None, 1) => Ok(()),
        (None, n) => Err(format!("{n} root elements")),
    }
}

#[test]
fn the_check_finds_malformed_documents() {
    assert!(well_formed("<?xml version=\"1.0\"?>\n<svg a=\"1\"><g><path d='M 0 0'/></g><!-- c --></svg>\n").is_ok());
    assert!(well_formed("<svg><g></svg>").is_err());
    assert!(well_formed("<svg><g></svg></g>").is_err());
    assert!(well_formed("<svg>a & b</svg>").is_err());
    assert!(well_formed("<svg a=1></svg>").is_err());
    assert!(well_formed("<svg a=\"1\" a=\"2\"></svg>").is_err());
    assert!(well_formed("<svg></svg><svg></svg>").is_err());
    assert!(well_formed("<svg>x &lt; y &#176; &#xB0;</svg>").is_ok());
}
