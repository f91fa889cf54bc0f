//! The web app's sources (`web/`, the generated `web/pkg/` aside) use no HTML injection
//! sink: text reaches the DOM through `textContent` and element builders only, and the
//! URL parameters read are whitelisted (each one parsed and range-checked where it is
//! read). A static scan, so that a new sink fails `npm test` before it ships.
#![cfg(not(target_arch = "wasm32"))]

use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            if p.file_name().is_some_and(|n| n != "pkg" && n != "node_modules") {
                sources(&p, out);
            }
        } else if p.extension().is_some_and(|x| x == "ts" || x == "html" || x == "mjs") {
            out.push(p);
        }
    }
}

fn web_sources() -> Vec<(PathBuf, String)> {
    let mut files = Vec::new();
    sources(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../web"), &mut files);
    assert!(files.len() > 20, "found {} web sources", files.len());
    files.into_iter().map(|f| (f.clone(), std::fs::read_to_string(&f).unwrap())).collect()
}

#[test]
fn no_html_injection_sinks() {
    const SINKS: [&str; 9] = [
        ".innerHTML",
        ".outerHTML",
        "insertAdjacentHTML",
        "document.write",
        "createContextualFragment",
        "eval(",
        "new Function(",
        ".srcdoc",
        "'text/html'",
    ];
    for (f, text) in web_sources() {
        for sink in SINKS {
            assert!(!text.contains(sink), "{}: uses {sink}", f.display());
        }
    }
}

#[test]
fn imported_svg_is_parsed_inert_and_url_parameters_are_whitelisted() {
    let mut parsers = 0;
    let mut params = Vec::new();
    for (f, text) in web_sources() {
        // SVG is parsed as XML into a document that is never attached (DOMParser with
        // image/svg+xml: scripts do not run, nothing loads); only path data is read from it.
        for (i, _) in text.match_indices("new DOMParser()") {
            parsers += 1;
            let line = &text[i..text[i..].find('\n').map_or(text.len(), |e| i + e)];
            assert!(line.contains("'image/svg+xml'"), "{}: {line}", f.display());
        }
        const GET: &str = "URLSearchParams(location.search).get('";
        for (i, _) in text.match_indices(GET) {
            let rest = &text[i + GET.len()..];
            params.push(rest[..rest.find('\'').unwrap()].to_string());
        }
        assert!(!text.contains("location.hash") && !text.contains("location.href ="), "{}", f.display());
    }
    assert!(parsers >= 1);
    params.sort();
    params.dedup();
    // Each is checked where it is read (`steps`: a whole number in 1..=1024; `demo`: one of
    // the demo ids, else the first demo).
    assert_eq!(params, ["demo", "steps"], "a new URL parameter needs a check and an entry here");
}
