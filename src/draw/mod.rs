//! Pictures for people to look at: captions in a bitmap font ([`text`]), marks and tiles on an
//! RGB8 picture ([`canvas`]), and the parametric dog's contact sheet ([`model_sheet`]), which
//! path traces the model's components, breeds and clips. The dataset's own contact sheet and
//! the report's gallery draw with these.

pub mod canvas;
pub mod model_sheet;
pub mod text;
