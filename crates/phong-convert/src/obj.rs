//! Wavefront OBJ and MTL: world-space geometry, one object per mesh instance, one MTL
//! material per scene material under its glTF name made safe for MTL (and `default`
//! for primitives without one); the `.mtl` opens with what OBJ cannot carry.

use std::borrow::Cow;
use std::fmt::Write;
use std::path::Path;

use glam::Vec3;
use phong_core::Material;
use phong_scene::Scene;

use crate::{Contents, ConvertError, OutputFile, png};

fn rgb(v: glam::Vec4) -> String {
    format!("{} {} {}", v.x, v.y, v.z)
}

fn material_block(
    out: &mut String,
    name: &str,
    m: &Material,
    map_kd: Option<&str>,
    map_ke: Option<&str>,
) {
    let _ = writeln!(out, "newmtl {name}");
    let _ = writeln!(out, "Ka {}", rgb(m.ambient));
    let _ = writeln!(out, "Kd {}", rgb(m.diffuse));
    let _ = writeln!(out, "Ks {}", rgb(m.specular));
    let _ = writeln!(out, "Ns {}", m.shininess);
    // MTL colours are reflectances in [0, 1]; emission above 1 (emissive_strength) is
    // clamped, and `not_carried` says so.
    let _ = writeln!(out, "Ke {}", rgb(m.emission.min(glam::Vec4::ONE)));
    let _ = writeln!(out, "d {}", m.diffuse.w);
    let _ = writeln!(out, "illum 2");
    if let Some(t) = map_kd {
        let _ = writeln!(out, "map_Kd {t}");
    }
    if let Some(t) = map_ke {
        let _ = writeln!(out, "map_Ke {t}");
    }
    out.push('\n');
}

/// The MTL name of each scene material: its glTF name with every character other than
/// ASCII letters, digits, `-`, `_` and `.` made `_` (MTL names end at white space, and
/// other tools choke on the rest), `materialN` without one; a name already taken (or
/// `default`, the material of primitives without one) gets `_N`, its index.
fn material_names(scene: &Scene) -> Vec<String> {
    let mut taken = std::collections::HashSet::from(["default".to_owned()]);
    scene
        .materials
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let safe: String = m
                .name
                .as_deref()
                .unwrap_or_default()
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            let mut name = if safe.is_empty() {
                format!("material{i}")
            } else {
                safe
            };
            while !taken.insert(name.clone()) {
                name = format!("{name}_{i}");
            }
            name
        })
        .collect()
}

/// What a scene holds that OBJ and MTL cannot carry, naming the materials affected.
pub(crate) fn not_carried(scene: &Scene) -> Vec<String> {
    let names = material_names(scene);
    let materials_where = |what: &str, pick: &dyn Fn(&phong_scene::SceneMaterial) -> bool| {
        let hit: Vec<&str> = scene
            .materials
            .iter()
            .zip(&names)
            .filter(|(m, _)| pick(m))
            .map(|(_, n)| n.as_str())
            .collect();
        (!hit.is_empty()).then(|| format!("{what} (materials {})", hit.join(", ")))
    };
    let textures = |m: &phong_scene::SceneMaterial| {
        let t = &m.textures;
        [
            t.base_color,
            t.emissive,
            t.metallic_roughness,
            t.normal,
            t.occlusion,
        ]
    };
    let mut lines: Vec<String> = [
        materials_where("normal textures", &|m| m.textures.normal.is_some()),
        materials_where("occlusion textures", &|m| m.textures.occlusion.is_some()),
        materials_where(
            "metallic-roughness textures: the GL values of their mean texel are written",
            &|m| m.textures.metallic_roughness.is_some(),
        ),
        materials_where("texture transforms (KHR_texture_transform)", &|m| {
            textures(m).iter().flatten().any(|t| t.transform.is_some())
        }),
        materials_where("textures on a second UV set", &|m| {
            textures(m).iter().flatten().any(|t| t.tex_coord > 0)
        }),
        materials_where("back-face GL materials unlike the front", &|m| {
            m.phong.back != m.phong.front
        }),
        materials_where("emission above 1, clamped to 1 in Ke", &|m| {
            m.phong.front.emission.truncate().max_element() > 1.0
        }),
        materials_where("alpha-mask cutoffs (MTL has only d)", &|m| {
            matches!(m.alpha, phong_scene::AlphaMode::Mask { .. })
        }),
    ]
    .into_iter()
    .flatten()
    .collect();
    if scene
        .meshes
        .iter()
        .flat_map(|m| &m.primitives)
        .any(|p| p.colors.is_some())
    {
        lines.push("vertex colours".to_owned());
    }
    if !scene.lights.is_empty() || !scene.cameras.is_empty() {
        lines.push(format!(
            "the lights ({}), cameras ({}), light model, shadow plane and exposure (OBJ has none)",
            scene.lights.len(),
            scene.cameras.len()
        ));
    }
    lines
}

/// The largest `.obj` written: OBJ repeats every instance's geometry in world space, so
/// a small glTF drawing one large mesh many times would otherwise fill the disk. The
/// `.obj` is streamed (never whole in memory); past this it is refused while it is
/// written, and nothing of it is left.
pub const MAX_OBJ_BYTES: u64 = 4 << 30;

/// The `.obj` (made as it is written; refused once it passes [`MAX_OBJ_BYTES`]), its
/// `.mtl` and the texture PNGs.
pub(crate) fn files<'a>(
    scene: Cow<'a, Scene>,
    output: &Path,
) -> Result<Vec<OutputFile<'a>>, ConvertError> {
    files_within(scene, output, MAX_OBJ_BYTES)
}

/// [`files`], the `.obj` refused once it passes `max_bytes`.
fn files_within<'a>(
    scene: Cow<'a, Scene>,
    output: &Path,
    max_bytes: u64,
) -> Result<Vec<OutputFile<'a>>, ConvertError> {
    let stem = output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_owned();
    let dir = output.parent().unwrap_or(Path::new(""));
    let mtl_name = format!("{stem}.mtl");
    let texture_name = |image: usize| format!("{stem}_texture{image}.png");
    let mut textures = std::collections::BTreeSet::new();

    let names = material_names(&scene);
    let mut mtl = String::from("# written by phong: GL parameters of each material\n");
    for line in crate::not_carried(&scene, crate::Format::Obj) {
        let _ = writeln!(mtl, "# not carried: {line}");
    }
    mtl.push('\n');
    material_block(&mut mtl, "default", &Material::GL_DEFAULT, None, None);
    for (i, m) in scene.materials.iter().enumerate() {
        let kd = m.textures.base_color.map(|t| t.image);
        let ke = m.textures.emissive.map(|t| t.image);
        textures.extend(kd);
        textures.extend(ke);
        material_block(
            &mut mtl,
            &names[i],
            &m.phong.front,
            kd.map(texture_name).as_deref(),
            ke.map(texture_name).as_deref(),
        );
    }
    let mut files = vec![OutputFile::bytes(dir.join(&mtl_name), mtl.into_bytes())];
    for &image in &textures {
        files.push(OutputFile::bytes(
            dir.join(texture_name(image)),
            png(&scene, image)?,
        ));
    }
    let path = output.to_path_buf();
    let obj = OutputFile {
        path: path.clone(),
        contents: Contents::Streamed(Box::new(move |out| {
            let mut counted = Counted { out, bytes: 0 };
            write_obj(&scene, &names, &mtl_name, &mut counted, max_bytes).map_err(|e| match e {
                ObjError::Io(source) => ConvertError::Io {
                    path: path.clone(),
                    source,
                },
                ObjError::TooLarge(e) => e,
            })
        })),
    };
    files.insert(0, obj);
    Ok(files)
}

/// Counts the bytes written through it.
struct Counted<'a> {
    out: &'a mut dyn std::io::Write,
    bytes: u64,
}

impl std::io::Write for Counted<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.out.write(buf)?;
        self.bytes += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Why writing the `.obj` stopped.
enum ObjError {
    Io(std::io::Error),
    TooLarge(ConvertError),
}

impl From<std::io::Error> for ObjError {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}

/// The `.obj` text: each instance an object, its vertices in world space.
fn write_obj(
    scene: &Scene,
    names: &[String],
    mtl_name: &str,
    obj: &mut Counted<'_>,
    max_bytes: u64,
) -> Result<(), ObjError> {
    use std::io::Write as _;
    writeln!(obj, "# written by phong\nmtllib {mtl_name}")?;
    let (mut v_base, mut vt_base, mut vn_base) = (1usize, 1usize, 1usize);
    for (k, instance) in scene.instances.iter().enumerate() {
        if obj.bytes > max_bytes {
            return Err(ObjError::TooLarge(ConvertError::TooLarge {
                what: format!(
                    "the OBJ of {} instances (at instance {k}; OBJ repeats each instance's geometry in world space, .glb keeps instances)",
                    scene.instances.len()
                ),
                limit: max_bytes,
            }));
        }
        let Some(mesh) = scene.meshes.get(instance.mesh) else {
            continue;
        };
        writeln!(
            obj,
            "o {}",
            instance
                .name
                .clone()
                .unwrap_or_else(|| format!("node{}", instance.node))
        )?;
        for p in &mesh.primitives {
            for v in &p.positions {
                let w = instance.world_from_local.transform_point3(Vec3::from(*v));
                writeln!(obj, "v {} {} {}", w.x, w.y, w.z)?;
            }
            for n in &p.normals {
                let w = (instance.normal_matrix * Vec3::from(*n)).normalize_or_zero();
                writeln!(obj, "vn {} {} {}", w.x, w.y, w.z)?;
            }
            let uvs = p.tex_coords.first();
            if let Some(uvs) = uvs {
                for uv in uvs {
                    // OBJ's v runs up, glTF's down.
                    writeln!(obj, "vt {} {}", uv[0], 1.0 - uv[1])?;
                }
            }
            let material = p
                .material
                .and_then(|m| names.get(m))
                .map_or("default", String::as_str);
            writeln!(obj, "usemtl {material}")?;
            for tri in p.indices.chunks_exact(3) {
                let order = if instance.flips_winding {
                    [tri[0], tri[2], tri[1]]
                } else {
                    [tri[0], tri[1], tri[2]]
                };
                write!(obj, "f")?;
                for i in order {
                    let i = i as usize;
                    if uvs.is_some() {
                        write!(obj, " {}/{}/{}", v_base + i, vt_base + i, vn_base + i)?;
                    } else {
                        write!(obj, " {}//{}", v_base + i, vn_base + i)?;
                    }
                }
                writeln!(obj)?;
            }
            v_base += p.positions.len();
            vn_base += p.normals.len();
            vt_base += uvs.map_or(0, Vec::len);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Many instances of one mesh stop the OBJ at the limit while it is written, with an
    /// error that names the instances and the way out; within it, every instance is
    /// written.
    #[test]
    fn an_obj_past_the_limit_is_refused_while_it_is_built() {
        let mut scene = Scene::empty();
        scene.meshes.push(phong_scene::Mesh {
            name: None,
            primitives: vec![phong_scene::Primitive {
                positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                normals: vec![[0.0, 0.0, 1.0]; 3],
                indices: vec![0, 1, 2],
                ..phong_scene::Primitive::default()
            }],
            weights: Vec::new(),
        });
        let instance = phong_scene::Instance {
            node: 0,
            name: None,
            mesh: 0,
            world_from_local: glam::Mat4::IDENTITY,
            normal_matrix: glam::Mat3::IDENTITY,
            flips_winding: false,
            placement: None,
            skin: None,
        };
        scene.instances = vec![instance; 100];
        let obj = |limit| {
            files_within(Cow::Borrowed(&scene), Path::new("out.obj"), limit).expect("files")[0]
                .to_bytes()
        };
        let error = obj(2000).expect_err("over the limit").to_string();
        assert!(
            error.contains("the OBJ of 100 instances") && error.contains("larger than 2000 bytes"),
            "{error}"
        );
        let text = String::from_utf8(obj(1 << 20).expect("within the limit")).expect("text");
        assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 100);
    }
}
