//! What a recording logs once, off the timeline: the scenario and summary documents, the
//! capsule's shape, and the names and styles of every series — the flight's, the limit
//! lines', and each abandoned branch's (named after its rewind). A rewritten recording logs
//! them again.

use nalgebra::Vector3;
use rerun::RecordingStream;

use super::columns::LimitSeries;
use super::entities::{branch, jet_series};
use descent_core::control::JetId;
use descent_core::sim::Summary;
use descent_scenario::Scenario;

/// The limit lines' colour (RGBA) and width (UI points): grey and thin beside the data.
const LIMIT_COLOR: u32 = 0x9E9E9EFF;
const LIMIT_WIDTH: f32 = 1.0;

/// The α and ω_x deploy criteria of `scenario` (the summary judges |α| and |ω_x| against
/// them). α is a spatial angle of attack, whose equations hold for α ≥ 0 (a flight below
/// is flagged as leaving the model's branch), so it gets one line; ω_x is a signed rate, so
/// its magnitude criterion gets two, at ±.
pub fn limit_series(scenario: &Scenario) -> [LimitSeries; 2] {
    let criteria = &scenario.config.criteria;
    [
        LimitSeries {
            path: super::entities::ALPHA_LIMIT,
            row: vec![criteria.alpha_max_rad],
            names: vec!["alpha limit"],
        },
        LimitSeries {
            path: super::entities::OMEGA_X_LIMIT,
            row: vec![criteria.omega_x_max_rad_s, -criteria.omega_x_max_rad_s],
            names: vec!["omega_x limit", "-omega_x limit"],
        },
    ]
}

/// The scenario document, the world's axes, the capsule's shape and the limit lines' styles.
pub fn log_world(
    rec: &RecordingStream,
    scenario: &Scenario,
    limits: &[LimitSeries],
) -> rerun::RecordingStreamResult<()> {
    rec.log_static("/scenario", &rerun::TextDocument::from_markdown(scenario_markdown(scenario)))?;
    for limit in limits {
        let count = limit.row.len();
        let lines = rerun::SeriesLines::new()
            .with_names(limit.names.iter().copied())
            .with_colors(std::iter::repeat_n(LIMIT_COLOR, count))
            .with_widths(std::iter::repeat_n(LIMIT_WIDTH, count));
        rec.log_static(limit.path, &lines)?;
    }
    rec.log_static("/world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    let cone = cone_mesh(scenario.config.model.vehicle.base_radius_m, scenario.config.model.vehicle.length_m);
    rec.log_static(
        "/world/capsule/body",
        &rerun::Mesh3D::new(cone.positions)
            .with_vertex_normals(cone.normals)
            .with_triangle_indices(cone.triangles)
            .with_albedo_factor(0xC8A064FF),
    )
}

/// The names and styles of the sample series (`series`: paths and names) and the jets'
/// series; of the flight's own when `number` is None, else of abandoned branch `number`
/// (under its prefix, each name saying which rewind abandoned it).
pub fn log_series_styles(
    rec: &RecordingStream,
    series: &[(&'static str, &'static str)],
    number: Option<usize>,
) -> rerun::RecordingStreamResult<()> {
    let prefix = number.map(branch).unwrap_or_default();
    let name = |name: String| match number {
        Some(n) => format!("{name}, abandoned at rewind {n}"),
        None => name,
    };
    for (path, label) in series {
        rec.log_static(
            format!("{prefix}{path}"),
            &rerun::SeriesLines::new().with_names([name(label.to_string())]),
        )?;
    }
    for jet in JetId::ALL {
        let lines = rerun::SeriesLines::new()
            .with_names([name(format!("{jet} on"))])
            .with_interpolation_mode(rerun::components::InterpolationMode::StepAfter);
        rec.log_static(format!("{prefix}{}", jet_series(jet, "on")), &lines)?;
        rec.log_static(
            format!("{prefix}{}", jet_series(jet, "firing_duration_s")),
            &rerun::SeriesPoints::new().with_names([name(format!("{jet} firing duration (s)"))]),
        )?;
        rec.log_static(
            format!("{prefix}{}", jet_series(jet, "firing_impulse_n_s")),
            &rerun::SeriesPoints::new().with_names([name(format!("{jet} firing impulse (N*s)"))]),
        )?;
    }
    Ok(())
}

/// A static text document at `/<name>` (the journal goes to `/journal`).
pub fn log_document(rec: &RecordingStream, name: &str, text: &str) -> rerun::RecordingStreamResult<()> {
    // The journal is TOML; the debrief is a table of plain text.
    let language = if name == "debrief" { "text" } else { "toml" };
    let document = rerun::TextDocument::from_markdown(format!("```{language}\n{text}\n```"));
    rec.log_static(format!("/{name}"), &document)
}

pub fn log_summary(rec: &RecordingStream, summary: &Summary) -> rerun::RecordingStreamResult<()> {
    rec.log_static("/summary", &rerun::TextDocument::from_markdown(summary_markdown(summary)))
}

fn scenario_markdown(scenario: &Scenario) -> String {
    let mut text = format!(
        "# Scenario `{}`\n\n{}\n\nFrom {}.\n",
        scenario.config.name,
        scenario.description,
        scenario.source.label()
    );
    if !scenario.overrides.is_empty() {
        text.push_str("\nOverrides:\n");
        for o in &scenario.overrides {
            text.push_str(&format!("- `{}`\n", o.text));
        }
    }
    text.push_str("\n```toml\n");
    text.push_str(&scenario.source.text);
    text.push_str("\n```\n");
    text
}

fn summary_markdown(summary: &Summary) -> String {
    let json = serde_json::to_string_pretty(summary).unwrap_or_default();
    format!("# Summary\n\n```text\n{summary}```\n\n```json\n{json}\n```\n")
}

/// A cone along the body x axis: the base (heat shield) at x = 0 facing the flow, the apex
/// at x = −L. Each triangle has its own vertices and normal so the facets shade.
fn cone_mesh(radius_m: f64, length_m: f64) -> ConeMesh {
    const RIM: usize = 32;
    let (r, l) = (radius_m, length_m);
    let rim = |i: usize| {
        let angle = (i % RIM) as f64 / RIM as f64 * std::f64::consts::TAU;
        Vector3::new(0.0, r * angle.cos(), r * angle.sin())
    };
    let (apex, centre) = (Vector3::new(-l, 0.0, 0.0), Vector3::zeros());
    let mut mesh = ConeMesh::default();
    for i in 0..RIM {
        let (a, b) = (rim(i), rim(i + 1));
        mesh.push([apex, b, a]);
        mesh.push([centre, a, b]);
    }
    mesh
}

/// Triangles with per-face normals.
#[derive(Default)]
struct ConeMesh {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
}

impl ConeMesh {
    fn push(&mut self, corners: [Vector3<f64>; 3]) {
        let normal = (corners[1] - corners[0]).cross(&(corners[2] - corners[0])).normalize();
        let first = self.positions.len() as u32;
        for corner in corners {
            self.positions.push([corner.x as f32, corner.y as f32, corner.z as f32]);
            self.normals.push([normal.x as f32, normal.y as f32, normal.z as f32]);
        }
        self.triangles.push([first, first + 1, first + 2]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cone_mesh_faces_outwards() {
        let cone = cone_mesh(1.25, 2.0);
        assert_eq!(cone.triangles.len(), 64);
        assert!(cone.triangles.iter().flatten().all(|&i| (i as usize) < cone.positions.len()));
        // The base faces forward (+x), the sides away from the axis.
        for (triangle, _) in cone.triangles.iter().zip(0..) {
            let [a, b, c] = triangle.map(|i| Vector3::from(cone.positions[i as usize]).cast::<f64>());
            let centroid = (a + b + c) / 3.0;
            let n = Vector3::from(cone.normals[triangle[0] as usize]).cast::<f64>();
            let outward = if centroid.x.abs() < 1e-6 {
                Vector3::x()
            } else {
                Vector3::new(0.0, centroid.y, centroid.z)
            };
            assert!(n.dot(&outward) > 0.0, "{triangle:?}");
        }
    }
}
