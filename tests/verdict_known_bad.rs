//! PROBE (temporary)
mod common;

use serde_json::{Value, json};

fn run_json(name: &str, mut j: Value, end_s: f64, patch: impl Fn(&mut Value)) -> patwin::sim::Summary {
    patch(&mut j);
    let path = common::scenario_path(name);
    let mut s = patwin::scenario::parse(&path, &serde_json::to_string(&j).unwrap()).unwrap();
    let shift = s.duration_s - end_s;
    s.shift_events(shift);
    let (summary, _) = common::run(s, name, None, 0);
    summary
}

fn ideal(j: &mut Value) { j["realism"] = json!({"profile": "ideal"}); }

#[test]
fn probe() {
    let base = std::env::var("BASE").unwrap();
    let tag = std::env::var("TAG").unwrap_or_default();
    let end: f64 = std::env::var("END").ok().and_then(|x| x.parse().ok()).unwrap_or(20.0);
    let patch = std::env::var("PATCH").unwrap_or_default();
    let keep_realism = std::env::var("REAL").is_ok();
    let t0 = std::time::Instant::now();
    let s = run_json(&base, common::json(&base), end, |j| {
        if !keep_realism { ideal(j); }
        for item in patch.split(';').filter(|x| !x.is_empty()) {
            let (ptr, val) = item.split_once('=').unwrap();
            let v: Value = serde_json::from_str(val).unwrap();
            // create path
            let parts: Vec<&str> = ptr.trim_start_matches('/').split('/').collect();
            let mut cur = &mut *j;
            for (i, k) in parts.iter().enumerate() {
                let last = i == parts.len() - 1;
                if let Ok(idx) = k.parse::<usize>() { if cur.is_array() {
                    if last { cur[idx] = v.clone(); break; } cur = &mut cur[idx]; continue; } }
                if last { cur[*k] = v.clone(); break; }
                if cur.get(*k).is_none() { cur[*k] = json!({}); }
                cur = &mut cur[*k];
            }
        }
    });
    println!("CASE {tag} ({base}, end {end}, {patch}) wall {:.1} s\n{}", t0.elapsed().as_secs_f64(), s.table());
    for f in &s.failures { println!("FAILURE {:?}: {}", f.kind, f.what); }
    for w in &s.saturation_windows { println!("SATWIN {} {:.1}-{:.1} {} {:.4}", w.window, w.from_s, w.until_s, w.joint, w.fraction); }
}
