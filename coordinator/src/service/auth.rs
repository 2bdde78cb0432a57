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
        let Some(token) = &self.token else {
            return true;
        };
        let Some(given) = header.and_then(|h| h.strip_prefix(b"Bearer ")) else {
            return false;
        };
        bool::from(given.ct_eq(token))
    }
}

impl Interceptor for TokenCheck {
    fn call(&mut self, request: Request<()>) -> Result<Request<()>, Status> {
        if self.token.is_none() {
            return Ok(request);
        }
        let header = request.metadata().get("authorization");
        match header {
            None => Err(Status::unauthenticated(
                "missing authorization metadata: this coordinator requires a token (authorization: Bearer <token>)",
            )),
            Some(h) if self.accepts(Some(h.as_bytes())) => Ok(request),
            Some(_) => Err(Status::unauthenticated("wrong token")),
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
    }
}
