<!-- Texture-coordinate conventions of the mesh loaders: the same card as OBJ (flip_tex_coords
     default true, and explicitly false) and as ASCII PLY with normals and uvs (flip_tex_coords
     default false, and explicitly true), all sharing one referenced bilinear PNG texture
     (<ref name="reflectance" id>) through one referenced BSDF. Flipped cards show the texture
     upside down. The rotated card sits in front (z = 0.2) where it overlaps its neighbours. Uniform constant light, max_depth 2. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <texture type="bitmap" id="letters">
        <string name="filename" value="assets/letters.png"/>
        <string name="filter_type" value="bilinear"/>
    </texture>
    <bsdf type="diffuse" id="card_material">
        <ref name="reflectance" id="letters"/>
    </bsdf>

    <integrator type="path">
        <integer name="max_depth" value="2"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="30"/>
        <transform name="to_world">
            <lookat origin="0, 0, 11" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="112"/>
            <integer name="height" value="84"/>
        </film>
    </sensor>

    <emitter type="constant">
        <rgb name="radiance" value="1, 1, 1"/>
    </emitter>

    <shape type="obj">
        <string name="filename" value="assets/card.obj"/>
        <transform name="to_world">
            <translate value="-1.1, 1.1, 0"/>
        </transform>
        <ref id="card_material"/>
    </shape>

    <shape type="obj">
        <string name="filename" value="assets/card.obj"/>
        <boolean name="flip_tex_coords" value="false"/>
        <transform name="to_world">
            <translate value="1.1, 1.1, 0"/>
        </transform>
        <ref id="card_material"/>
    </shape>

    <shape type="ply">
        <string name="filename" value="assets/card_ascii.ply"/>
        <transform name="to_world">
            <translate value="-1.1, -1.1, 0"/>
        </transform>
        <ref id="card_material"/>
    </shape>

    <shape type="ply">
        <string name="filename" value="assets/card_ascii.ply"/>
        <boolean name="flip_tex_coords" value="true"/>
        <transform name="to_world">
            <rotate z="1" angle="20"/>
            <translate value="1.1, -1.1, 0.2"/>
        </transform>
        <ref id="card_material"/>
    </shape>
</scene>
