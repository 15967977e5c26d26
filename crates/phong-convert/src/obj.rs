//! Wavefront OBJ and MTL: world-space geometry, one object per mesh instance, one MTL
//! material per scene material (and `default` for primitives without one).

use std::fmt::Write;
use std::path::Path;

use glam::Vec3;
use phong_core::Material;
use phong_scene::Scene;

use crate::{ConvertError, OutputFile, png};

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
    let _ = writeln!(out, "Ke {}", rgb(m.emission));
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

/// The `.obj`, its `.mtl` and the texture PNGs.
pub(crate) fn files(scene: &Scene, output: &Path) -> Result<Vec<OutputFile>, ConvertError> {
    let stem = output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_owned();
    let dir = output.parent().unwrap_or(Path::new(""));
    let mtl_name = format!("{stem}.mtl");
    let texture_name = |image: usize| format!("{stem}_texture{image}.png");
    let mut textures = std::collections::BTreeSet::new();

    let mut mtl = String::from("# written by phong: GL parameters of each material\n\n");
    material_block(&mut mtl, "default", &Material::GL_DEFAULT, None, None);
    for (i, m) in scene.materials.iter().enumerate() {
        let kd = m.textures.base_color.map(|t| t.image);
        let ke = m.textures.emissive.map(|t| t.image);
        textures.extend(kd);
        textures.extend(ke);
        material_block(
            &mut mtl,
            &format!("material{i}"),
            &m.phong.front,
            kd.map(texture_name).as_deref(),
            ke.map(texture_name).as_deref(),
        );
    }

    let mut obj = format!("# written by phong\nmtllib {mtl_name}\n");
    let (mut v_base, mut vt_base, mut vn_base) = (1usize, 1usize, 1usize);
    for instance in &scene.instances {
        let Some(mesh) = scene.meshes.get(instance.mesh) else {
            continue;
        };
        let _ = writeln!(
            obj,
            "o {}",
            instance
                .name
                .clone()
                .unwrap_or_else(|| format!("node{}", instance.node))
        );
        for p in &mesh.primitives {
            for v in &p.positions {
                let w = instance.world_from_local.transform_point3(Vec3::from(*v));
                let _ = writeln!(obj, "v {} {} {}", w.x, w.y, w.z);
            }
            for n in &p.normals {
                let w = (instance.normal_matrix * Vec3::from(*n)).normalize_or_zero();
                let _ = writeln!(obj, "vn {} {} {}", w.x, w.y, w.z);
            }
            let uvs = p.tex_coords.first();
            if let Some(uvs) = uvs {
                for uv in uvs {
                    // OBJ's v runs up, glTF's down.
                    let _ = writeln!(obj, "vt {} {}", uv[0], 1.0 - uv[1]);
                }
            }
            let material = p
                .material
                .map_or_else(|| "default".to_owned(), |m| format!("material{m}"));
            let _ = writeln!(obj, "usemtl {material}");
            for tri in p.indices.chunks_exact(3) {
                let order = if instance.flips_winding {
                    [tri[0], tri[2], tri[1]]
                } else {
                    [tri[0], tri[1], tri[2]]
                };
                obj.push('f');
                for i in order {
                    let i = i as usize;
                    if uvs.is_some() {
                        let _ = write!(obj, " {}/{}/{}", v_base + i, vt_base + i, vn_base + i);
                    } else {
                        let _ = write!(obj, " {}//{}", v_base + i, vn_base + i);
                    }
                }
                obj.push('\n');
            }
            v_base += p.positions.len();
            vn_base += p.normals.len();
            vt_base += uvs.map_or(0, Vec::len);
        }
    }
    let mut files = vec![
        OutputFile {
            path: output.to_path_buf(),
            bytes: obj.into_bytes(),
        },
        OutputFile {
            path: dir.join(&mtl_name),
            bytes: mtl.into_bytes(),
        },
    ];
    for image in textures {
        files.push(OutputFile {
            path: dir.join(texture_name(image)),
            bytes: png(scene, image)?,
        });
    }
    Ok(files)
}
