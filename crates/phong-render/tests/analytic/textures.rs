//! Texture slots (base colour, emissive, metallic-roughness, normal, occlusion), alpha
//! modes and vertex colours against the reference.

use super::*;

/// 4 x 4 texels of distinct colours (sRGB-encoded bytes), row-major from the top.
fn checker_image() -> phong_scene::Image {
    let mut rgba8 = Vec::new();
    for j in 0..4u8 {
        for i in 0..4u8 {
            rgba8.extend([40 + 60 * i, 30 + 70 * j, 200 - 40 * i, 255]);
        }
    }
    phong_scene::Image {
        name: None,
        width: 4,
        height: 4,
        rgba8,
    }
}

fn srgb_decode(byte: u8) -> f64 {
    let c = f64::from(byte) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The quad with UVs (0, 0) at the top left to (1, 1) at the bottom right.
fn textured_quad() -> Primitive {
    let mut q = quad(0.0, 1.0, 1, 0);
    q.tex_coords = vec![
        q.positions
            .iter()
            .map(|p| [(p[0] + 1.0) / 2.0, (1.0 - p[1]) / 2.0])
            .collect(),
    ];
    q
}

fn texture_ref(transform: Option<phong_scene::TextureTransform>) -> phong_scene::TextureRef {
    phong_scene::TextureRef {
        image: 0,
        tex_coord: 0,
        color_space: phong_scene::ColorSpace::Srgb,
        wrap: [phong_scene::Wrap::Repeat; 2],
        linear_filter: false,
        transform,
    }
}

/// A base colour texture modulates the lit colour (GL_MODULATE) after sRGB decoding,
/// the specular sum is added after texturing, and KHR_texture_transform moves texels.
#[test]
fn textured_quad_modulates_the_lit_colour_texel_by_texel() {
    let Some(ctx) = context() else { return };
    let (_, light) = light_kinds()[0];
    let model = LightModel {
        separate_specular: true,
        ..LightModel::GL_DEFAULT
    };
    let view = top_view(false);
    let lighting = eye_lighting(&[light], Materials::both(plastic()), model, &view);
    let offset = phong_scene::TextureTransform {
        offset: [0.25, 0.5],
        rotation: 0.0,
        scale: [1.0, 1.0],
    };
    for transform in [None, Some(offset)] {
        let mut m = material(plastic(), false);
        m.textures.base_color = Some(texture_ref(transform));
        let mut s = scene(vec![textured_quad()], vec![m], vec![light]);
        s.images.push(checker_image());
        let image_data = checker_image();
        let mut off = Offscreen::with_context(ctx.clone(), &s).expect("upload");
        let (image, _) = off
            .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
            .expect("render");
        let c = compare(&image, |i, j| {
            let p = pixel_point(&view, i, j, 0.0);
            let (mut u, mut v) = ((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0);
            if let Some(t) = transform {
                u += f64::from(t.offset[0]);
                v += f64::from(t.offset[1]);
            }
            let (ti, tj) = (
                ((u.rem_euclid(1.0)) * 4.0).floor() as u32,
                ((v.rem_euclid(1.0)) * 4.0).floor() as u32,
            );
            let at = ((tj * 4 + ti) * 4) as usize;
            let texel = DVec3::new(
                srgb_decode(image_data.rgba8[at]),
                srgb_decode(image_data.rgba8[at + 1]),
                srgb_decode(image_data.rgba8[at + 2]),
            );
            let m = view.view_from_world.as_dmat4();
            let lit = phong_core::evaluate_vertex(
                &lighting,
                m.transform_point3(p),
                m.transform_vector3(DVec3::Z),
            )
            .front
            .clamped();
            Some(encode_linear(
                lit.primary.truncate() * texel + lit.secondary.truncate(),
            ))
        });
        assert!(
            c.over_one == 0,
            "transform {transform:?}: {} pixels over 1/255 (max {:.2})",
            c.over_one,
            c.max_error
        );
    }
}

/// A metallic-roughness texture maps each texel to Phong with the importer's closed form,
/// its specular bounded to [0, 1] under the displayed fit
/// (`phong_scene::mapping::texel_terms`): the renderer's WGSL copy agrees under both fits
/// (the texture's metals at low roughness have Ks up to 16 unbounded).
#[test]
fn metallic_roughness_texels_use_the_importers_mapping() {
    for fit in [MaterialFit::Displayed, MaterialFit::Radiance] {
        let Some(ctx) = context() else { return };
        metallic_roughness_texels_under(ctx, fit);
    }
}

fn metallic_roughness_texels_under(ctx: phong_render::GpuContext, fit: MaterialFit) {
    let (_, light) = light_kinds()[1];
    let base = [0.9f32, 0.6, 0.3, 1.0];
    let mut m = material(plastic(), false);
    m.source = MaterialSource::MetallicRoughness {
        base_color: base,
        metallic: 1.0,
        roughness: 1.0,
        emissive: [0.0; 3],
        emissive_strength: 1.0,
    };
    let used = match fit {
        MaterialFit::Displayed => MappingChoice::Displayed,
        MaterialFit::Radiance => MappingChoice::ClosedForm,
    };
    m.mapping_error = Some(MappingErrors {
        used,
        displayed: BrdfError::default(),
        closed_form: BrdfError::default(),
        fitted: BrdfError::default(),
        assimp: BrdfError::default(),
    });
    let mut mr = phong_scene::Image {
        name: None,
        width: 4,
        height: 4,
        rgba8: Vec::new(),
    };
    for j in 0..4u8 {
        for i in 0..4u8 {
            // green: roughness, blue: metallic.
            mr.rgba8.extend([0, 40 + 60 * i, 85 * j, 255]);
        }
    }
    let mut t = texture_ref(None);
    t.color_space = phong_scene::ColorSpace::Linear;
    m.textures.metallic_roughness = Some(t);
    let mut s = scene(vec![textured_quad()], vec![m], vec![light]);
    s.images.push(mr.clone());
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(false);
    let model = LightModel::GL_DEFAULT;
    let (image, _) = off
        .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
        .expect("render");
    let c = compare(&image, |i, j| {
        let p = pixel_point(&view, i, j, 0.0);
        let (u, v) = ((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0);
        let (ti, tj) = ((u * 4.0).floor() as usize, (v * 4.0).floor() as usize);
        let at = (tj * 4 + ti) * 4;
        let roughness = f32::from(mr.rgba8[at + 1]) / 255.0;
        let metallic = f32::from(mr.rgba8[at + 2]) / 255.0;
        let terms = phong_scene::mapping::texel_terms(
            Vec3::new(base[0], base[1], base[2]),
            metallic,
            roughness,
            fit,
        );
        // The material's own emission stays (the texture maps the reflectances only).
        let texel_material =
            phong_scene::mapping::gl_material(&terms, plastic().emission.truncate(), 1.0);
        let lighting = eye_lighting(&[light], Materials::both(texel_material), model, &view);
        Some(reference_at(&lighting, &view, p, DVec3::Z, false))
    });
    assert!(
        c.over_one == 0,
        "{fit:?}: {} pixels over 1/255 (max {:.2})",
        c.over_one,
        c.max_error
    );
}

fn lit_front(lighting: &Lighting, view: &View, p: DVec3) -> phong_core::SideColor {
    let m = view.view_from_world.as_dmat4();
    phong_core::evaluate_vertex(
        lighting,
        m.transform_point3(p),
        m.transform_vector3(DVec3::Z),
    )
    .front
    .clamped()
}

/// The checker texel under a pixel of the textured quad.
fn checker_texel(view: &View, i: u32, j: u32) -> [u8; 4] {
    let p = pixel_point(view, i, j, 0.0);
    let (u, v) = ((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0);
    let (ti, tj) = ((u * 4.0).floor() as usize, (v * 4.0).floor() as usize);
    let at = (tj * 4 + ti) * 4;
    let data = checker_image().rgba8;
    [data[at], data[at + 1], data[at + 2], data[at + 3]]
}

/// An emissive texture adds emission times the texel to the lit colour (no base
/// texture: nothing modulates).
#[test]
fn emissive_texture_adds_to_the_lit_colour() {
    let Some(ctx) = context() else { return };
    let (_, light) = light_kinds()[0];
    let mut lit = plastic();
    lit.emission = Vec4::new(0.3, 0.2, 0.1, 1.0);
    let mut m = material(lit, false);
    m.textures.emissive = Some(texture_ref(None));
    let mut s = scene(vec![textured_quad()], vec![m], vec![light]);
    s.images.push(checker_image());
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(false);
    let model = LightModel::GL_DEFAULT;
    let (image, _) = off
        .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
        .expect("render");
    // The reference without emission, plus emission x texel.
    let mut dark = lit;
    dark.emission = Vec4::new(0.0, 0.0, 0.0, 1.0);
    let lighting = eye_lighting(&[light], Materials::both(dark), model, &view);
    let c = compare(&image, |i, j| {
        let t = checker_texel(&view, i, j);
        let texel = DVec3::new(srgb_decode(t[0]), srgb_decode(t[1]), srgb_decode(t[2]));
        let l = lit_front(&lighting, &view, pixel_point(&view, i, j, 0.0));
        Some(encode_linear(
            l.primary.truncate() + lit.emission.truncate().as_dvec3() * texel,
        ))
    });
    assert!(
        c.over_one == 0,
        "{} pixels over 1/255 (max {:.2})",
        c.over_one,
        c.max_error
    );
}

/// Alpha MASK discards texels below the cutoff (the background shows); BLEND composites
/// back to front whatever the order of the scene's nodes.
#[test]
fn alpha_mask_discards_and_blend_sorts_back_to_front() {
    let Some(ctx) = context() else { return };
    let (_, light) = light_kinds()[0];
    let model = LightModel::GL_DEFAULT;
    let view = top_view(false);

    // MASK: texels with alpha 0 in a checker.
    let mut image_data = checker_image();
    for (k, px) in image_data.rgba8.chunks_mut(4).enumerate() {
        px[3] = if (k + k / 4) % 2 == 0 { 255 } else { 0 };
    }
    let mut m = material(plastic(), false);
    m.alpha = AlphaMode::Mask { cutoff: 0.5 };
    m.textures.base_color = Some(texture_ref(None));
    let mut s = scene(vec![textured_quad()], vec![m], vec![light]);
    s.images.push(image_data.clone());
    let mut off = Offscreen::with_context(ctx.clone(), &s).expect("upload");
    let (image, _) = off
        .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
        .expect("render");
    let mut discarded = 0;
    for j in 0..SIZE {
        for i in 0..SIZE {
            let p = pixel_point(&view, i, j, 0.0);
            let (u, v) = ((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0);
            let k = (v * 4.0).floor() as usize * 4 + (u * 4.0).floor() as usize;
            let transparent = image_data.rgba8[k * 4 + 3] == 0;
            let px = image.get_pixel(i, j).0;
            if transparent {
                discarded += 1;
                assert_eq!(px[..3], [0, 0, 0], "pixel ({i}, {j}) should be discarded");
            } else {
                assert!(px[..3] != [0, 0, 0], "pixel ({i}, {j}) was discarded");
            }
        }
    }
    assert_eq!(discarded, (SIZE * SIZE / 2) as usize);

    // BLEND: two half-transparent quads, the far one listed last.
    let blend = |colour: Vec4| {
        let mut m = material(
            Material {
                emission: colour.with_w(1.0),
                ambient: Vec4::new(0.0, 0.0, 0.0, 1.0),
                diffuse: Vec3::ZERO.extend(0.5),
                specular: Vec4::new(0.0, 0.0, 0.0, 1.0),
                shininess: 0.0,
            },
            false,
        );
        m.alpha = AlphaMode::Blend;
        m
    };
    let near = quad(0.5, 0.8, 1, 0);
    let far = quad(0.0, 1.0, 1, 1);
    let s = scene(
        vec![near, far],
        vec![
            blend(Vec4::new(1.0, 0.0, 0.0, 1.0)),
            blend(Vec4::new(0.0, 0.0, 1.0, 1.0)),
        ],
        vec![],
    );
    off.gpu_scene = off.renderer.upload(&off.ctx, &s).expect("upload");
    let plain = RenderSettings {
        light_model: LightModel {
            ambient: Vec4::ZERO,
            ..model
        },
        ..settings(Shading::Fragment, model)
    };
    let (image, report) = off
        .render_view(&s, &view, &plain, SIZE, SIZE)
        .expect("render");
    assert_eq!(report.draws, 2);
    // Blending happens on the encoded 8-bit values: far over black, then near over it.
    let centre = image.get_pixel(SIZE / 2, SIZE / 2).0;
    let far_over_black = (255.0 * 0.5_f64).round();
    let expected = [255.0 * 0.5, 0.0, far_over_black * 0.5];
    for k in 0..3 {
        assert!(
            (f64::from(centre[k]) - expected[k]).abs() <= 1.5,
            "centre {centre:?}, expected {expected:?}"
        );
    }
}

/// Vertex colours scale ambient and diffuse (glColorMaterial AMBIENT_AND_DIFFUSE).
#[test]
fn vertex_colours_scale_ambient_and_diffuse() {
    let Some(ctx) = context() else { return };
    let (_, light) = light_kinds()[1];
    let mut q = quad(0.0, 1.0, 1, 0);
    let colour = [0.2f32, 0.9, 0.5, 1.0];
    q.colors = Some(vec![colour; q.positions.len()]);
    let s = scene(vec![q], vec![material(plastic(), false)], vec![light]);
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(false);
    let model = LightModel::GL_DEFAULT;
    for shading in [Shading::Fragment, Shading::Vertex] {
        let (image, _) = off
            .render_view(&s, &view, &settings(shading, model), SIZE, SIZE)
            .expect("render");
        let c4 = Vec4::from_array(colour);
        let coloured = Material {
            ambient: (plastic().ambient.truncate() * c4.truncate()).extend(1.0),
            diffuse: plastic().diffuse * c4,
            ..plastic()
        };
        let lighting = eye_lighting(&[light], Materials::both(coloured), model, &view);
        if shading == Shading::Fragment {
            let c = compare_quad(&image, &lighting, &view, false);
            assert!(
                c.over_one == 0,
                "{} pixels over 1/255 (max {:.2})",
                c.over_one,
                c.max_error
            );
        } else {
            // Per vertex on two triangles: the corner pixels match the corner vertices'
            // colour within the interpolation over half a pixel.
            let corner = lit_front(&lighting, &view, pixel_point(&view, 0, SIZE - 1, 0.0));
            let want = encode_linear((corner.primary + corner.secondary).truncate());
            let got = image.get_pixel(0, SIZE - 1).0;
            for k in 0..3 {
                assert!(
                    (f64::from(got[k]) - want[k]).abs() < 3.0,
                    "{got:?} vs {want:?}"
                );
            }
        }
    }
}

/// A plane with a known normal texture (4 x 4 texels of tilted normals, scaled by
/// `normalTexture.scale`) and an occlusion texture, shaded per fragment, equals the f64
/// model at the perturbed normals (tangent +x, bitangent `cross(n, t) w` = +y, as glTF
/// defines the frame) with the ambient terms scaled by `1 + strength (texel - 1)`, within
/// the 1/255 of the other analytic tests.
#[test]
fn normal_and_occlusion_textures_match_the_reference_at_the_perturbed_normals() {
    let Some(ctx) = context() else { return };
    let (_, light) = light_kinds()[1];
    let (normal_scale, occlusion_strength) = (0.8f32, 0.5f32);
    let mut normals = phong_scene::Image {
        name: None,
        width: 4,
        height: 4,
        rgba8: Vec::new(),
    };
    let mut occlusion = normals.clone();
    for j in 0..4u8 {
        for i in 0..4u8 {
            // x and y tilted both ways, z towards the viewer.
            normals
                .rgba8
                .extend([40 + 58 * i, 215 - 58 * j, 200 + 15 * (i % 2), 255]);
            occlusion.rgba8.extend([30 + 70 * ((i + j) % 4), 0, 0, 255]);
        }
    }
    let mut m = material(plastic(), false);
    let linear = |image| phong_scene::TextureRef {
        image,
        color_space: phong_scene::ColorSpace::Linear,
        ..texture_ref(None)
    };
    m.textures.normal = Some(linear(0));
    m.textures.occlusion = Some(linear(1));
    m.textures.normal_scale = normal_scale;
    m.textures.occlusion_strength = occlusion_strength;
    let mut q = textured_quad();
    q.tangents = Some(vec![[1.0, 0.0, 0.0, 1.0]; q.positions.len()]);
    let mut s = scene(vec![q], vec![m], vec![light]);
    s.images.push(normals.clone());
    s.images.push(occlusion.clone());
    let mut off = Offscreen::with_context(ctx, &s).expect("upload");
    let view = top_view(false);
    let model = LightModel::GL_DEFAULT;
    let (image, _) = off
        .render_view(&s, &view, &settings(Shading::Fragment, model), SIZE, SIZE)
        .expect("render");
    let c = compare(&image, |i, j| {
        let p = pixel_point(&view, i, j, 0.0);
        let (u, v) = ((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0);
        let (ti, tj) = ((u * 4.0).floor() as usize, (v * 4.0).floor() as usize);
        let at = (tj * 4 + ti) * 4;
        let channel = |image: &phong_scene::Image, k: usize| f64::from(image.rgba8[at + k]) / 255.0;
        let scale = f64::from(normal_scale);
        let texel = DVec3::new(
            (channel(&normals, 0) * 2.0 - 1.0) * scale,
            (channel(&normals, 1) * 2.0 - 1.0) * scale,
            channel(&normals, 2) * 2.0 - 1.0,
        );
        let (t, b, n) = (DVec3::X, DVec3::Z.cross(DVec3::X), DVec3::Z);
        let perturbed = (t * texel.x + b * texel.y + n * texel.z).normalize();
        let ambient_scale = 1.0 + f64::from(occlusion_strength) * (channel(&occlusion, 0) - 1.0);
        let mut occluded = plastic();
        let ambient = (occluded.ambient.truncate().as_dvec3() * ambient_scale).as_vec3();
        occluded.ambient = ambient.extend(occluded.ambient.w);
        let lighting = eye_lighting(&[light], Materials::both(occluded), model, &view);
        Some(reference_at(&lighting, &view, p, perturbed, false))
    });
    assert!(
        c.over_one == 0,
        "{} pixels over 1/255 (max {:.2})",
        c.over_one,
        c.max_error
    );
    // The texture changes the picture: the unperturbed plane differs.
    let flat = compare(&image, |i, j| {
        let lighting = eye_lighting(&[light], Materials::both(plastic()), model, &view);
        Some(reference_at(
            &lighting,
            &view,
            pixel_point(&view, i, j, 0.0),
            DVec3::Z,
            false,
        ))
    });
    assert!(
        flat.over_one > flat.covered / 2,
        "{} of {}",
        flat.over_one,
        flat.covered
    );
}
