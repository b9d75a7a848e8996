//! ViSP's camera files: the `<camera>` block of a model-based tracker settings file
//! (`<conf><camera><u0/><v0/><px/><py/></camera>`) and the files `vpXmlParserCamera` writes
//! (`<root><camera><name/><image_width/><image_height/><model><type/>…</model></camera></root>`,
//! with models `perspectiveProjWithoutDistortion` and `perspectiveProjWithDistortion`).

use std::path::Path;

use roxmltree::{Document, Node};

use super::{Camera, Distortion};
use crate::VisionError;

fn field_err(path: &Path, doc: &Document, node: Node, field: &str, reason: String) -> VisionError {
    let pos = doc.text_pos_at(node.range().start);
    VisionError::CameraField {
        path: path.to_path_buf(),
        field: format!("{field} (line {})", pos.row),
        reason,
    }
}

/// The trimmed text of a model's `<type>`.
fn kind<'a>(model: &Node<'a, '_>) -> &'a str {
    child(*model, "type")
        .and_then(|t| t.text())
        .map(str::trim)
        .unwrap_or("")
}

fn child<'a, 'i>(node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|c| c.has_tag_name(name))
}

/// The number in `<name>` below `node`.
fn number(path: &Path, doc: &Document, node: Node, name: &str) -> Result<f64, VisionError> {
    let Some(c) = child(node, name) else {
        return Err(field_err(
            path,
            doc,
            node,
            &format!("<{}>", node.tag_name().name()),
            format!("missing <{name}>"),
        ));
    };
    let text = c.text().unwrap_or("").trim();
    text.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| {
            field_err(
                path,
                doc,
                c,
                &format!("<{name}>"),
                format!("expected a finite number, got {text:?}"),
            )
        })
}

impl Camera {
    /// Reads a camera file by its extension: OpenCV YAML for `.yml`/`.yaml`, ViSP XML
    /// otherwise (`name` selects a camera in a `vpXmlParserCamera` file).
    pub fn from_file(path: impl AsRef<Path>, name: Option<&str>) -> Result<Camera, VisionError> {
        let path = path.as_ref();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match ext.as_str() {
            "yml" | "yaml" => Camera::from_opencv_yaml(path),
            _ => Camera::from_visp_xml(path, name),
        }
    }

    /// Reads a ViSP camera file (either layout, see the module doc). With several cameras in a
    /// `vpXmlParserCamera` file, `name` picks one (the first when `None`); the model with
    /// distortion is preferred when both are present.
    pub fn from_visp_xml(
        path: impl AsRef<Path>,
        name: Option<&str>,
    ) -> Result<Camera, VisionError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| VisionError::CameraRead {
            path: path.to_path_buf(),
            source,
        })?;
        let doc = Document::parse(&text).map_err(|e| VisionError::CameraSyntax {
            path: path.to_path_buf(),
            reason: format!("not well-formed XML: {e}"),
        })?;
        let root = doc.root_element();
        let cameras: Vec<Node> = root
            .children()
            .filter(|c| c.has_tag_name("camera"))
            .collect();
        let camera = match name {
            None => cameras.first().copied(),
            Some(n) => cameras
                .iter()
                .copied()
                .find(|c| child(*c, "name").and_then(|x| x.text()).map(str::trim) == Some(n)),
        };
        let Some(camera) = camera else {
            let what = name.map_or("no <camera> element".to_string(), |n| {
                format!("no <camera> whose <name> is {n:?}")
            });
            return Err(VisionError::CameraField {
                path: path.to_path_buf(),
                field: format!("<{}>", root.tag_name().name()),
                reason: format!("{what} below the root element"),
            });
        };
        let models: Vec<Node> = camera
            .children()
            .filter(|c| c.has_tag_name("model"))
            .collect();
        if models.is_empty() {
            // Tracker settings layout: intrinsics directly in <camera>, no distortion.
            let cam = Camera::from_visp(
                number(path, &doc, camera, "px")?,
                number(path, &doc, camera, "py")?,
                number(path, &doc, camera, "u0")?,
                number(path, &doc, camera, "v0")?,
                None,
            );
            return cam.map_err(|e| field_err(path, &doc, camera, "<camera>", e.to_string()));
        }
        let model = models
            .iter()
            .find(|m| kind(m) == "perspectiveProjWithDistortion")
            .or_else(|| models.iter().find(|m| kind(m) == "perspectiveProjWithoutDistortion"))
            .copied()
            .ok_or_else(|| {
                field_err(
                    path,
                    &doc,
                    models[0],
                    "<model><type>",
                    format!(
                        "unknown projection model {:?}: expected perspectiveProjWithoutDistortion or perspectiveProjWithDistortion",
                        kind(&models[0])
                    ),
                )
            })?;
        let distortion = if kind(&model) == "perspectiveProjWithDistortion" {
            Distortion::Visp {
                kud: number(path, &doc, model, "kud")?,
                kdu: number(path, &doc, model, "kdu")?,
            }
        } else {
            Distortion::None
        };
        let size = match (child(camera, "image_width"), child(camera, "image_height")) {
            (Some(_), Some(_)) => {
                let w = number(path, &doc, camera, "image_width")?;
                let h = number(path, &doc, camera, "image_height")?;
                if w.fract() != 0.0 || h.fract() != 0.0 || w < 1.0 || h < 1.0 {
                    return Err(field_err(
                        path,
                        &doc,
                        camera,
                        "<image_width>/<image_height>",
                        format!("expected positive whole numbers of pixels, got {w}×{h}"),
                    ));
                }
                Some([w as u32, h as u32])
            }
            _ => None,
        };
        Camera::new(
            size,
            number(path, &doc, model, "px")?,
            number(path, &doc, model, "py")?,
            number(path, &doc, model, "u0")?,
            number(path, &doc, model, "v0")?,
            distortion,
        )
        .map_err(|e| field_err(path, &doc, model, "<model>", e.to_string()))
    }
}
