<!-- Shading normals of meshes under the rotated envmap: a binary PLY blob with positions and uvs
     only (vertex normals recomputed, angle-weighted) and the same blob with face_normals true,
     both textured with the PNG through their uvs; a low-poly OBJ sphere with its own vertex
     normals (face_normals false, given explicitly) and the same with face_normals true, both
     plastic so the envmap's reflection shows the normals. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="path">
        <integer name="max_depth" value="-1"/>
        <integer name="rr_depth" value="3"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0, 0.8, 6" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="96"/>
            <integer name="height" value="72"/>
        </film>
    </sensor>

    <emitter type="envmap">
        <string name="filename" value="assets/envmap.exr"/>
        <transform name="to_world">
            <rotate y="1" angle="150"/>
        </transform>
    </emitter>

    <bsdf type="diffuse" id="blob_material">
        <texture type="bitmap" name="reflectance">
            <string name="filename" value="assets/letters.png"/>
        </texture>
    </bsdf>

    <shape type="ply">
        <string name="filename" value="assets/blob_binary.ply"/>
        <transform name="to_world">
            <scale value="0.8"/>
            <rotate y="1" angle="20"/>
            <translate value="-1.05, 0.95, 0"/>
        </transform>
        <ref id="blob_material"/>
    </shape>

    <shape type="ply">
        <string name="filename" value="assets/blob_binary.ply"/>
        <boolean name="face_normals" value="true"/>
        <transform name="to_world">
            <scale value="0.8"/>
            <rotate y="1" angle="20"/>
            <translate value="1.05, 0.95, 0"/>
        </transform>
        <ref id="blob_material"/>
    </shape>

    <shape type="obj">
        <string name="filename" value="assets/lowpoly_sphere.obj"/>
        <boolean name="face_normals" value="false"/>
        <transform name="to_world">
            <scale value="0.8"/>
            <translate value="-1.05, -0.95, 0"/>
        </transform>
        <bsdf type="plastic">
            <rgb name="diffuse_reflectance" value="0.15, 0.3, 0.15"/>
        </bsdf>
    </shape>

    <shape type="obj">
        <string name="filename" value="assets/lowpoly_sphere.obj"/>
        <boolean name="face_normals" value="true"/>
        <transform name="to_world">
            <scale value="0.8"/>
            <translate value="1.05, -0.95, 0"/>
        </transform>
        <bsdf type="plastic">
            <rgb name="diffuse_reflectance" value="0.15, 0.3, 0.15"/>
        </bsdf>
    </shape>
</scene>
