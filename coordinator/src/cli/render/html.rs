//! The HTML replay of a recorded run: one self-contained file (inline SVG scene, inline script,
//! the frames embedded as JSON) with play/pause, a step slider, a speed selector and the robots
//! coloured by their controller's current state.

use super::Recording;
use super::svg;
use serde::Serialize;
use sim_core::params::{BODY_RADIUS_M, TICK_S};
use std::fmt::Write;

/// Colours of the controller states, by index (cycled beyond).
const STATE_COLOURS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
];

#[derive(Serialize)]
struct Data<'a> {
    mission: &'a str,
    seed: u64,
    score: f64,
    dt: f64,
    robots: usize,
    body_radius: f64,
    states: &'a [String],
    state_colours: &'a [&'a str],
    robot_colours: Vec<String>,
    /// Per frame: `p` = x, y, heading of each robot, flattened; `s` = state of each (-1 none).
    frames: Vec<FrameData>,
}

#[derive(Serialize)]
struct FrameData {
    p: Vec<f64>,
    s: Vec<i64>,
}

fn round(x: f64, scale: f64) -> f64 {
    (x * scale).round() / scale
}

/// The embedded data, as JSON safe inside a `<script>` element.
fn data_json(rec: &Recording) -> String {
    let n = rec.frames.first().map_or(0, |f| f.poses.len());
    let data = Data {
        mission: &rec.mission,
        seed: rec.seed,
        score: rec.score,
        dt: TICK_S,
        robots: n,
        body_radius: BODY_RADIUS_M,
        states: &rec.state_names,
        state_colours: &STATE_COLOURS,
        robot_colours: (0..n).map(|i| svg::robot_colour(i, n)).collect(),
        frames: rec
            .frames
            .iter()
            .map(|f| FrameData {
                p: f.poses
                    .iter()
                    .flat_map(|p| [round(p[0], 1e4), round(p[1], 1e4), round(p[2], 1e3)])
                    .collect(),
                s: f.states
                    .iter()
                    .map(|s| s.map_or(-1, |k| k as i64))
                    .collect(),
            })
            .collect(),
    };
    serde_json::to_string(&data)
        .expect("plain data serialises")
        .replace("</", "<\\/")
}

const STYLE: &str = "body{font-family:sans-serif;margin:1em;color:#222}\
#controls{display:flex;gap:.8em;align-items:center;margin:.5em 0}\
#scrub{width:40em;max-width:60vw}#clock{font-variant-numeric:tabular-nums}\
#legend span.sw{display:inline-block;width:1em;height:1em;margin:0 .3em 0 1em;\
vertical-align:middle;border:1px solid #000;border-radius:50%}\
svg{border:1px solid #ccc;max-width:95vw;height:auto}";

const SCRIPT: &str = r##"(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("run-data").textContent);
  const NS = "http://www.w3.org/2000/svg";
  const last = D.frames.length - 1;
  const trailSteps = 50;
  const trails = document.getElementById("trails");
  const bots = document.getElementById("bots");
  const scrub = document.getElementById("scrub");
  const play = document.getElementById("play");
  const speed = document.getElementById("speed");
  const clock = document.getElementById("clock");
  const legend = document.getElementById("legend");
  const el = (name, attrs, parent) => {
    const e = document.createElementNS(NS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    parent.appendChild(e);
    return e;
  };
  const colour = (i, s) => s < 0 || D.states.length === 0
    ? D.robot_colours[i] : D.state_colours[s % D.state_colours.length];
  const robots = [];
  for (let i = 0; i < D.robots; i++) {
    robots.push({
      trail: el("polyline", { fill: "none", stroke: D.robot_colours[i],
        "stroke-width": 0.005, opacity: 0.6 }, trails),
      body: el("circle", { r: D.body_radius, stroke: "#000", "stroke-width": 0.004 }, bots),
      tick: el("line", { stroke: "#000", "stroke-width": 0.006 }, bots),
    });
  }
  if (D.states.length === 0) {
    legend.textContent = "This controller has no states: each robot keeps its own colour.";
  } else {
    legend.textContent = "Robot colour = current state:";
    D.states.forEach((name, k) => {
      const sw = document.createElement("span");
      sw.className = "sw";
      sw.style.background = D.state_colours[k % D.state_colours.length];
      legend.appendChild(sw);
      legend.appendChild(document.createTextNode(name));
    });
  }
  let step = 0, playing = false, lastTime = null, carry = 0;
  function draw() {
    const f = D.frames[step];
    for (let i = 0; i < D.robots; i++) {
      const x = f.p[3 * i], y = -f.p[3 * i + 1], h = f.p[3 * i + 2];
      const r = robots[i];
      r.body.setAttribute("cx", x);
      r.body.setAttribute("cy", y);
      r.body.setAttribute("fill", colour(i, f.s[i]));
      r.tick.setAttribute("x1", x);
      r.tick.setAttribute("y1", y);
      r.tick.setAttribute("x2", x + D.body_radius * Math.cos(h));
      r.tick.setAttribute("y2", y - D.body_radius * Math.sin(h));
      const pts = [];
      for (let k = Math.max(0, step - trailSteps); k <= step; k++) {
        const g = D.frames[k].p;
        pts.push(g[3 * i] + "," + (-g[3 * i + 1]));
      }
      r.trail.setAttribute("points", pts.join(" "));
    }
    scrub.value = step;
    clock.textContent = "step " + step + " / " + last + ", t = " +
      (step * D.dt).toFixed(1) + " s";
  }
  function setPlaying(on) {
    playing = on;
    play.textContent = on ? "Pause" : "Play";
    lastTime = null;
    carry = 0;
    if (on) requestAnimationFrame(tick);
  }
  function tick(now) {
    if (!playing) return;
    if (lastTime !== null) {
      carry += (now - lastTime) / 1000 * Number(speed.value) / D.dt;
      const advance = Math.floor(carry);
      carry -= advance;
      step = Math.min(last, step + advance);
      draw();
      if (step >= last) { setPlaying(false); return; }
    }
    lastTime = now;
    requestAnimationFrame(tick);
  }
  play.addEventListener("click", () => {
    if (!playing && step >= last) step = 0;
    setPlaying(!playing);
  });
  scrub.addEventListener("input", () => { step = Number(scrub.value); draw(); });
  // FILE.html#step=N opens at step N; #play (or #step=N&play) starts playing at once.
  const hash = new URLSearchParams(location.hash.slice(1));
  if (hash.has("step")) step = Math.max(0, Math.min(last, Math.floor(Number(hash.get("step"))) || 0));
  draw();
  if (hash.has("play")) setPlaying(true);
})();"##;

/// The HTML replay page.
pub(crate) fn player(rec: &Recording) -> String {
    let (x, y, w, h) = svg::view_box(&rec.arena);
    let last = rec.frames.len().saturating_sub(1);
    let title = svg::title(rec);
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{title}</h1>\n\
         <div id=\"controls\"><button id=\"play\" type=\"button\">Play</button>\n\
         <input id=\"scrub\" type=\"range\" min=\"0\" max=\"{last}\" value=\"0\" step=\"1\" \
         aria-label=\"step\">\n<label>speed <select id=\"speed\">"
    );
    for v in ["0.25", "0.5", "1", "2", "4", "8", "16", "32"] {
        let selected = if v == "4" { " selected" } else { "" };
        let _ = write!(s, "<option value=\"{v}\"{selected}>{v}x</option>");
    }
    let _ = write!(
        s,
        "</select></label>\n<span id=\"clock\"></span></div>\n\
         <svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"{x:.3} {:.3} {w:.3} {:.3}\" \
         width=\"800\" height=\"{:.0}\">\n",
        y + svg::TITLE_BAND_M,
        h - svg::TITLE_BAND_M,
        800.0 * (h - svg::TITLE_BAND_M) / w
    );
    s.push_str(&svg::scene(rec));
    s.push_str("<g id=\"trails\"></g>\n<g id=\"bots\"></g>\n</svg>\n<p id=\"legend\"></p>\n");
    let _ = write!(
        s,
        "<script type=\"application/json\" id=\"run-data\">{}</script>\n<script>\n{SCRIPT}\n\
         </script>\n</body>\n</html>\n",
        data_json(rec)
    );
    s
}
