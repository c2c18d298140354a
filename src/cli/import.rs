//! `splinetess import`: a file of another tool (GPX, glTF, CSV, GeoJSON, SVG) as scene JSON; and the
//! import flags that `render`, `tessellate`, `animate` and `check` share.

use splinetess::import::{self, Columns, Format as InputFormat, Options};
use splinetess::kind::KindName;
use splinetess::output::{self, Destination, Format};
use splinetess::{Error, Scene};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

// The options of the subcommand; its description is the `Command` variant's doc comment.
#[derive(clap::Args)]
pub struct Args {
    /// The file: .gpx, .gltf or .glb, .csv, .geojson, .svg (else --from).
    pub file: PathBuf,
    /// The scene JSON (default `-`: standard output).
    #[arg(short, long, default_value = "-")]
    pub output: PathBuf,
    /// The input's format, as --from: gpx, gltf, csv, geojson, svg.
    #[arg(long, value_name = "FORMAT", conflicts_with = "from")]
    pub format: Option<InputFormat>,
    #[command(flatten)]
    pub import: ImportArgs,
}

/// How an imported file becomes a scene (see the README's *Importing data*).
#[derive(clap::Args, Default)]
pub struct ImportArgs {
    /// The input's format, where its extension does not say: gpx, gltf, csv, geojson, svg.
    #[arg(long, value_name = "FORMAT")]
    pub from: Option<InputFormat>,
    /// Curve kind of point data (GPX, CSV, GeoJSON) [default: catmull-rom].
    #[arg(long)]
    pub kind: Option<KindName>,
    /// Knot spacing of catmull-rom, cardinal, kochanek-bartels [default: 0.5, centripetal].
    #[arg(long)]
    pub alpha: Option<f64>,
    /// samples_per_segment of every curve [default: adaptive, 0.1 px].
    #[arg(long)]
    pub samples: Option<u32>,
    /// Stroke width of every curve in pixels [default: 1.5].
    #[arg(long, value_name = "PX")]
    pub line_width: Option<f64>,
    /// Tangent point of the local east-north-up frame [default: the first point].
    #[arg(long, value_name = "LAT,LON", value_parser = parse_origin, allow_hyphen_values = true)]
    pub origin: Option<[f64; 2]>,
    /// Drop heights: points [east, north].
    #[arg(long = "2d")]
    pub flat: bool,
    /// Divide the file's times by N (N times faster).
    #[arg(long, value_name = "N")]
    pub speedup: Option<f64>,
    /// Leave the file's times out (no keyframe times, no movers).
    #[arg(long)]
    pub no_times: bool,
    /// No mover on curves with times.
    #[arg(long)]
    pub no_mover: bool,
    /// GPX: leave the waypoints out.
    #[arg(long)]
    pub no_waypoints: bool,
    /// CSV: the id column (one curve per id) [default: id, track, curve, track_id, name].
    #[arg(long, value_name = "COLUMN")]
    pub id: Option<String>,
    /// CSV: the x (or longitude) column [default: x, lon, longitude, lng].
    #[arg(long, value_name = "COLUMN")]
    pub x: Option<String>,
    /// CSV: the y (or latitude) column [default: y, lat, latitude].
    #[arg(long, value_name = "COLUMN")]
    pub y: Option<String>,
    /// CSV: the z (or height) column [default: z, ele, elevation, alt, altitude, height].
    #[arg(long, value_name = "COLUMN")]
    pub z: Option<String>,
    /// CSV: the time column, seconds or ISO 8601 [default: t, time, timestamp, seconds].
    #[arg(long, value_name = "COLUMN")]
    pub t: Option<String>,
    /// CSV: x and y are longitude and latitude in degrees (implied by lon/lat header names).
    #[arg(long)]
    pub geo: bool,
    /// glTF: view the scene through the file's camera of this name (the camera's, else its
    /// node's), at its rest pose.
    #[arg(long, value_name = "NAME")]
    pub camera: Option<String>,
    /// CSV: the character between fields, `\t` or `tab` for a tab [default: the most frequent
    /// of `,` `;` and tab in the header line].
    #[arg(long, value_name = "CHAR", value_parser = parse_delimiter)]
    pub delimiter: Option<u8>,
}

fn parse_origin(s: &str) -> Result<[f64; 2], String> {
    let bad = || format!("expected LAT,LON in degrees, got `{s}`");
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let lat: f64 = a.trim().parse().map_err(|_| bad())?;
    let lon: f64 = b.trim().parse().map_err(|_| bad())?;
    Ok([lat, lon])
}

fn parse_delimiter(s: &str) -> Result<u8, String> {
    let b = match s {
        "\\t" | "\t" => b'\t',
        _ if s.eq_ignore_ascii_case("tab") => b'\t',
        _ if s.len() == 1 && s.is_ascii() => s.as_bytes()[0],
        _ => {
            return Err(format!(
                "expected one ASCII character, `\\t` or `tab`, got `{s}`"
            ))
        }
    };
    match b {
        b'"' | b'\n' | b'\r' => Err(format!("`{}` cannot separate fields", b.escape_ascii())),
        _ => Ok(b),
    }
}

impl ImportArgs {
    /// The library's options.
    pub fn options(&self) -> Options {
        Options {
            kind: self.kind,
            alpha: self.alpha,
            samples: self.samples,
            line_width: self.line_width,
            origin: self.origin,
            flat: self.flat,
            speedup: self.speedup,
            no_times: self.no_times,
            no_mover: self.no_mover,
            no_waypoints: self.no_waypoints,
            columns: Columns {
                id: self.id.clone(),
                x: self.x.clone(),
                y: self.y.clone(),
                z: self.z.clone(),
                t: self.t.clone(),
            },
            geographic: self.geo,
            camera: self.camera.clone(),
            delimiter: self.delimiter,
        }
    }

    /// Whether any import flag is given (they mean nothing for a scene JSON).
    fn any(&self) -> bool {
        let o = self.options();
        self.from.is_some() || o != Options::default()
    }

    /// Whether `path` is imported (by `--from` or its extension) rather than read as a scene.
    pub fn imports(&self, path: &Path) -> bool {
        self.from.is_some() || InputFormat::of_path(path).is_some()
    }

    /// The scene `path` holds: imported when [`ImportArgs::imports`] says so, else its JSON;
    /// import flags with a scene JSON are refused.
    pub fn load(&self, path: &Path) -> Result<Option<Scene>, Error> {
        if self.imports(path) {
            return imported(path, self.from, &self.options()).map(Some);
        }
        if self.any() {
            return Err(Error::Usage(format!(
                "{}: the import flags (--from, --kind, --origin, …) apply to the files import \
                 reads (.gpx, .gltf, .glb, .csv, .geojson, .svg), not to a scene JSON",
                path.display()
            )));
        }
        Ok(None)
    }
}

/// The scene of an imported file, its warning line (an SVG's elements not drawn as they are)
/// on standard error.
fn imported(path: &Path, format: Option<InputFormat>, options: &Options) -> Result<Scene, Error> {
    let (scene, warning) = import::import_noting(path, format, options)?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    Ok(scene)
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<ExitCode, Error> {
    let Args {
        file,
        output,
        format,
        import,
    } = args;
    let dest = Destination::new(&output);
    Format::choose(&dest, None, &[Format::Json])?;
    let scene = imported(&file, format.or(import.from), &import.options())?;
    // What the commands would refuse is refused here too: a written scene is a valid one.
    scene.validate()?;
    output::write(&dest, |w| {
        serde_json::to_writer(&mut *w, &scene)
            .and_then(|()| {
                use std::io::Write;
                w.write_all(b"\n").map_err(serde_json::Error::io)
            })
            .map_err(|e| output::failed(std::io::Error::other(e)))
    })?;
    Ok(ExitCode::SUCCESS)
}
