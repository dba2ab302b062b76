//! Writing PNG files: frames with their masks outlined, and grids of them (the canvas
//! is the offline tools' one, `canvas`).
