//! Importing other formats: GPX, glTF (paths and cameras), SVG, CSV and GeoJSON.

mod formats;
mod gltf_camera;
mod svg;
mod tables;
mod tracks;
