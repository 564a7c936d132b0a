//! The page's files, embedded in the binary (no CDN: the page works offline).

/// One embedded file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Asset {
    /// Its path on the server.
    pub path: &'static str,
    /// Its `Content-Type`.
    pub content_type: &'static str,
    /// Its text.
    pub body: &'static str,
}

/// Every file of the page.
pub const ASSETS: [Asset; 3] = [
    Asset {
        path: "/",
        content_type: "text/html; charset=utf-8",
        body: include_str!("assets/index.html"),
    },
    Asset {
        path: "/app.js",
        content_type: "text/javascript; charset=utf-8",
        body: include_str!("assets/app.js"),
    },
    Asset {
        path: "/style.css",
        content_type: "text/css; charset=utf-8",
        body: include_str!("assets/style.css"),
    },
];

/// The file served at `path`, if any (`/index.html` is `/`).
pub fn asset(path: &str) -> Option<&'static Asset> {
    let path = if path == "/index.html" { "/" } else { path };
    ASSETS.iter().find(|a| a.path == path)
}

/// The page's Content-Security-Policy: its own files only, nothing from outside.
pub const CSP: &str = "default-src 'self'; img-src 'self' data:; connect-src 'self'; \
                       frame-ancestors 'none'; form-action 'none'";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_names_only_its_own_files() {
        let index = asset("/").unwrap().body;
        assert!(index.contains(r#"src="/app.js""#) && index.contains(r#"href="/style.css""#));
        // Nothing fetched from elsewhere (the SVG namespace is a name, not a fetch).
        for a in ASSETS {
            let body = a.body.replace("\"http://www.w3.org/2000/svg\"", "");
            assert!(
                !body.contains("http://") && !body.contains("https://"),
                "{}",
                a.path
            );
        }
        assert!(asset("/index.html").is_some() && asset("/nope").is_none());
    }
}
