//! The shared-token check of both services: `authorization: Bearer <token>` metadata,
//! compared in constant time. The health service is left open, so that container health checks
//! need no secret.

use std::sync::Arc;
use subtle::ConstantTimeEq;
use tonic::service::Interceptor;
use tonic::{Request, Status};

/// Accepts every request when no token is configured, else only those carrying it.
#[derive(Debug, Clone)]
pub struct TokenCheck {
    token: Option<Arc<[u8]>>,
}

impl TokenCheck {
    /// A check for `token` (none: no authentication).
    pub fn new(token: Option<String>) -> TokenCheck {
        TokenCheck {
            token: token.map(|t| Arc::from(t.into_bytes().into_boxed_slice())),
        }
    }

    /// Whether `header` (the value of the authorization metadata) carries the token.
    pub fn accepts(&self, header: Option<&[u8]>) -> bool {
        self.check(header).is_ok()
    }

    /// Checks `header`; the error says what is wrong without echoing what was sent. The scheme
    /// is matched case-insensitively, as HTTP schemes are.
    pub fn check(&self, header: Option<&[u8]>) -> Result<(), &'static str> {
        let Some(token) = &self.token else {
            return Ok(());
        };
        let Some(header) = header else {
            return Err(
                "missing authorization metadata: this coordinator requires a token (authorization: Bearer <token>)",
            );
        };
        let (scheme, given) = match header.iter().position(|b| *b == b' ') {
            Some(i) => (&header[..i], &header[i + 1..]),
            None => (header, &[][..]),
        };
        if !scheme.eq_ignore_ascii_case(b"bearer") {
            return Err(
                "the authorization metadata has no Bearer scheme: send `authorization: Bearer <token>`",
            );
        }
        if bool::from(given.ct_eq(token)) {
            Ok(())
        } else {
            Err("wrong token")
        }
    }
}

impl Interceptor for TokenCheck {
    fn call(&mut self, request: Request<()>) -> Result<Request<()>, Status> {
        if self.token.is_none() {
            return Ok(request);
        }
        let header = request
            .metadata()
            .get("authorization")
            .map(|h| h.as_bytes());
        match self.check(header) {
            Ok(()) => Ok(request),
            Err(why) => {
                // Logged without what was sent: a wrong token may be a near miss of the right one.
                let peer = request.remote_addr().map(|a| a.to_string());
                tracing::warn!(
                    peer = peer.as_deref().unwrap_or("unknown"),
                    "unauthenticated call refused: {why}"
                );
                Err(Status::unauthenticated(why))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_are_checked() {
        let open = TokenCheck::new(None);
        assert!(open.accepts(None));
        let check = TokenCheck::new(Some("s3cret".into()));
        assert!(check.accepts(Some(b"Bearer s3cret")));
        assert!(!check.accepts(Some(b"Bearer s3cre")));
        assert!(!check.accepts(Some(b"s3cret")));
        assert!(!check.accepts(None));
        // The scheme is case-insensitive; a missing scheme is named, not called a wrong token.
        assert!(check.accepts(Some(b"bearer s3cret")) && check.accepts(Some(b"BEARER s3cret")));
        assert!(
            check
                .check(Some(b"s3cret"))
                .unwrap_err()
                .contains("no Bearer scheme")
        );
        assert!(
            check
                .check(Some(b"Basic s3cret"))
                .unwrap_err()
                .contains("no Bearer scheme")
        );
        assert_eq!(check.check(Some(b"Bearer nope")), Err("wrong token"));
        assert!(check.check(None).unwrap_err().contains("missing"));
    }
}
