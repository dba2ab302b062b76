//! No function of the workspace's product code is longer than a screen (60 lines, its
//! signature and closing brace included): not on the real-time paths, not in the
//! offline tools. A function that needs more is two concepts. Every crate's `src/` is
//! parsed (binaries, the testkit and the fuzz checks too); tests (`#[test]` functions
//! and `#[cfg(test)]` items), benches and fuzz targets are not product code and are
//! left out.

use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// A screen, in lines.
const SCREEN: usize = 60;

/// Every `.rs` file under every crate's `src/` (the testkit's walk of the workspace).
fn sources(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = tests::crate_sources(root);
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

fn is_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("test")
            || (a.path().is_ident("cfg") && a.meta.require_list().is_ok_and(|l| l.tokens.to_string() == "test"))
    })
}

/// The functions longer than a screen, as (lines, name, first line).
#[derive(Default)]
struct Long(Vec<(usize, String, usize)>);

impl Long {
    /// From the `fn` keyword to the body's closing brace.
    fn check(&mut self, sig: &syn::Signature, body: &syn::Block) {
        let (first, last) = (sig.fn_token.span.start().line, body.brace_token.span.close().end().line);
        let lines = last - first + 1;
        if lines > SCREEN {
            self.0.push((lines, sig.ident.to_string(), first));
        }
    }
}

impl<'a> Visit<'a> for Long {
    fn visit_item_fn(&mut self, f: &'a syn::ItemFn) {
        if is_test(&f.attrs) {
            return;
        }
        self.check(&f.sig, &f.block);
        syn::visit::visit_item_fn(self, f);
    }
    fn visit_impl_item_fn(&mut self, f: &'a syn::ImplItemFn) {
        if is_test(&f.attrs) {
            return;
        }
        self.check(&f.sig, &f.block);
        syn::visit::visit_impl_item_fn(self, f);
    }
    fn visit_trait_item_fn(&mut self, f: &'a syn::TraitItemFn) {
        if let Some(body) = &f.default {
            self.check(&f.sig, body);
        }
        syn::visit::visit_trait_item_fn(self, f);
    }
    fn visit_item_mod(&mut self, m: &'a syn::ItemMod) {
        if !is_test(&m.attrs) {
            syn::visit::visit_item_mod(self, m);
        }
    }
    fn visit_item_impl(&mut self, i: &'a syn::ItemImpl) {
        if !is_test(&i.attrs) {
            syn::visit::visit_item_impl(self, i);
        }
    }
}

fn long_functions(text: &str) -> Result<Vec<(usize, String, usize)>, syn::Error> {
    let file = syn::parse_file(text)?;
    let mut long = Long::default();
    long.visit_file(&file);
    Ok(long.0)
}

#[test]
fn no_function_of_the_product_is_longer_than_a_screen() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let files = sources(root);
    assert!(files.len() > 100, "found only {} source files under {}", files.len(), root.display());
    let mut found = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let long = long_functions(&text).unwrap_or_else(|e| panic!("{}: does not parse: {e}", path.display()));
        for (lines, name, line) in long {
            found.push(format!("{}:{line} `{name}` is {lines} lines", path.strip_prefix(root).unwrap().display()));
        }
    }
    assert!(found.is_empty(), "functions longer than a screen ({SCREEN} lines):\n{}", found.join("\n"));
}

/// The checker sees what it is for: a long free function, a long method, a long
/// trait default; it skips tests.
#[test]
fn the_checker_finds_long_functions_and_skips_tests() {
    let body = "    let _ = 1;\n".repeat(SCREEN);
    let text = format!(
        "fn free() {{\n{body}}}\nstruct S;\nimpl S {{ fn method(&self) {{\n{body}}} }}\n\
         trait T {{ fn default_one(&self) {{\n{body}}} }}\n#[test]\nfn a_test() {{\n{body}}}\n\
         #[cfg(test)]\nmod tests {{ fn helper() {{\n{body}}} }}\nfn short() {{ }}\n\
         #[cfg(not(test))]\nfn gated() {{\n{body}}}\n"
    );
    let names: Vec<String> = long_functions(&text).unwrap().into_iter().map(|(_, n, _)| n).collect();
    assert_eq!(names, ["free", "method", "default_one", "gated"]);
    let just = format!("fn fits() {{\n{}}}\n", "    let _ = 1;\n".repeat(SCREEN - 2));
    assert!(long_functions(&just).unwrap().is_empty(), "a function of exactly a screen fits");
}
