//! Pictures: the golden scenes, strokes and fills measured in pixels, titles and legends, SVG
//! and PDF output, and world coordinates.

mod fill_rule;
mod golden;
mod overlay;
mod strokes;
mod vector_output;
mod world;
