//! The canonical text of a network (its 50 weights in order, shortest round-trip decimal form,
//! separated by spaces) and serde support, so that networks can be keys, records and files.

use super::network::{N_WEIGHTS, Network};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The canonical text of `network`: `parse_network(&print_network(n)) == n` for every network.
pub fn print_network(network: &Network) -> String {
    let parts: Vec<String> = network.weights().iter().map(|w| format!("{w}")).collect();
    parts.join(" ")
}

/// Reads 50 whitespace-separated weights; the error names the bad token or count.
pub fn parse_network(text: &str) -> Result<Network, String> {
    let mut weights = Vec::with_capacity(N_WEIGHTS);
    for (i, token) in text.split_whitespace().enumerate() {
        let w: f64 = token
            .parse()
            .map_err(|_| format!("weight {i}: `{token}` is not a number"))?;
        weights.push(w);
    }
    if weights.len() != N_WEIGHTS {
        return Err(format!(
            "expected {N_WEIGHTS} weights, found {}",
            weights.len()
        ));
    }
    Network::from_slice(&weights).map_err(|e| e.to_string())
}

impl Serialize for Network {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.weights().as_slice().serialize(s)
    }
}

impl<'de> Deserialize<'de> for Network {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Network, D::Error> {
        let weights = Vec::<f64>::deserialize(d)?;
        Network::from_slice(&weights).map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_round_trips_and_rejects_bad_input() {
        let w: [f64; N_WEIGHTS] = std::array::from_fn(|i| (i as f64 - 25.0) / 5.1);
        let n = Network::new(w).unwrap();
        assert_eq!(parse_network(&print_network(&n)).unwrap(), n);
        assert!(parse_network("1 2 3").unwrap_err().contains("50"));
        assert!(parse_network(&"x ".repeat(50)).unwrap_err().contains("`x`"));
        assert!(parse_network(&"9 ".repeat(50)).is_err(), "out of [-5, 5]");
    }
}
