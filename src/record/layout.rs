//! A Foxglove layout for a run (`layout.json` beside `run.mcap`): the 3D
//! view following the first robot, with plots of every robot's speed and
//! of the first robot's wheels, pivot and estimator. Generated from the
//! run's own robots and wheels, so every panel names topics and fields the
//! recording has (Foxglove: "Layouts", "Import from file").

use serde_json::{Value, json};

use crate::sim::World;

/// Robots whose speed the speed plot shows (more would be unreadable).
pub(crate) const SPEED_PLOT_ROBOTS: usize = 8;

/// One plot line: a message path (`/topic.field[index]`) and its legend.
fn line(path: String, label: &str) -> Value {
    json!({
        "value": path,
        "enabled": true,
        "timestampMethod": "receiveTime",
        "label": label,
    })
}

fn plot(title: &str, lines: Vec<Value>) -> Value {
    json!({
        "foxglovePanelTitle": title,
        "paths": lines,
        "showXAxisLabels": true,
        "showYAxisLabels": true,
        "showLegend": true,
        "legendDisplay": "top",
        "isSynced": true,
        "xAxisVal": "timestamp",
    })
}

/// Panels `ids` stacked top to bottom, in equal shares.
fn column(ids: &[String]) -> Value {
    match ids {
        [] => Value::Null,
        [one] => json!(one),
        [first, rest @ ..] => json!({
            "direction": "column",
            "first": first,
            "second": column(rest),
            "splitPercentage": 100.0 / ids.len() as f64,
        }),
    }
}

/// The layout of a run of `s` in `w`, as Foxglove imports it.
pub(crate) fn layout(w: &World) -> Value {
    let mut plots = Plots::default();
    plots.add(
        "Plot!speed",
        "Ground speed, m/s",
        w.model
            .robots
            .iter()
            .take(SPEED_PLOT_ROBOTS)
            .map(|r| line(format!("/{}/state.speed", r.name), &r.name))
            .collect(),
    );
    if let Some(r) = w.model.robots.first() {
        first_robot_plots(w, r, &mut plots);
    }
    let Plots { mut config, ids } = plots;
    config.insert("3D!world".into(), world_panel(w));
    json!({
        "configById": config,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": { "speed": 1.0 },
        "layout": {
            "direction": "row",
            "first": "3D!world",
            "second": column(&ids),
            "splitPercentage": 55.0,
        },
    })
}

/// The plot panels of a layout, in the order they were added.
#[derive(Default)]
struct Plots {
    config: serde_json::Map<String, Value>,
    ids: Vec<String>,
}

impl Plots {
    /// A plot panel `id` titled `title` of `lines` (none: no panel).
    fn add(&mut self, id: &str, title: &str, lines: Vec<Value>) {
        if !lines.is_empty() {
            self.config.insert(id.into(), plot(title, lines));
            self.ids.push(id.to_string());
        }
    }
}

/// The first robot's plots: its wheels' slip and force, its pivots, its
/// controller's side torques and slip set-point, its estimate.
fn first_robot_plots(w: &World, r: &crate::sim::RobotModel, plots: &mut Plots) {
    let wheels = |field: &str| -> Vec<Value> {
        r.desc
            .wheels
            .iter()
            .map(|wd| line(format!("/{}/wheel/{}.{field}", r.name, wd.link), &wd.link))
            .collect()
    };
    plots.add(
        "Plot!slip",
        &format!("{}: slip ratio", r.name),
        wheels("slip"),
    );
    plots.add(
        "Plot!fx",
        &format!("{}: longitudinal force, N", r.name),
        wheels("fx"),
    );
    plots.add(
        "Plot!pivot",
        &format!("{}: pivot angle, rad", r.name),
        r.desc
            .pivots
            .iter()
            .enumerate()
            .map(|(k, p)| line(format!("/{}/state.pivot[{k}]", r.name), &p.name))
            .collect(),
    );
    if r.drive.trace().is_some() {
        plots.add(
            "Plot!sides",
            &format!("{}: side torques from steering, N m", r.name),
            vec![
                line(format!("/{}/control.sides[0]", r.name), "left"),
                line(format!("/{}/control.sides[1]", r.name), "right"),
            ],
        );
        let slip_control = w.model.formation.as_ref().is_some_and(|f| f.slip_control);
        if let (true, Some(wd)) = (slip_control, r.desc.wheels.first()) {
            plots.add(
                "Plot!set_point",
                &format!("{}/{}: slip and its set-point", r.name, wd.link),
                vec![
                    line(format!("/{}/wheel/{}.slip", r.name, wd.link), "slip"),
                    line(format!("/{}/control.set_point[0]", r.name), "set-point"),
                ],
            );
        }
    }
    if r.estimator.is_some() {
        plots.add(
            "Plot!estimate",
            &format!("{}: forward speed, estimate and truth, m/s", r.name),
            vec![
                line(format!("/{}/estimate.u", r.name), "estimate"),
                line(format!("/{}/estimate_truth.u", r.name), "truth"),
            ],
        );
    }
}

/// The 3D panel: terrain and robots, following the first robot's root.
fn world_panel(w: &World) -> Value {
    let follow = w
        .model
        .robots
        .first()
        .map(|r| format!("{}/{}", r.name, r.desc.bodies[0].name))
        .unwrap_or_else(|| "world".into());
    let mut topics = serde_json::Map::new();
    topics.insert(super::scene::TOPIC.into(), json!({ "visible": true }));
    if w.state.ruts.is_some() {
        topics.insert(super::ruts::TOPIC.into(), json!({ "visible": true }));
    }
    json!({
        "foxglovePanelTitle": "terrain and robots",
        "followMode": "follow-position",
        "followTf": follow,
        "cameraState": {
            "perspective": true,
            "distance": 12.0,
            "phi": 60.0,
            "thetaOffset": 45.0,
            "target": [0.0, 0.0, 0.0],
            "targetOffset": [0.0, 0.0, 0.0],
            "targetOrientation": [0.0, 0.0, 0.0, 1.0],
            "fovy": 45.0,
            "near": 0.05,
            "far": 5000.0,
        },
        "scene": { "transforms": { "showLabel": false, "axisScale": 0.3 } },
        "topics": topics,
        "transforms": {},
        "layers": {},
    })
}
