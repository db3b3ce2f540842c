<!-- JPEG and EXR bitmaps and a checkerboard on rectangles under a uniform constant
     environment (max_depth 2), plus a directional light for contrast: the single-channel JPEG
     (exactly decodable DC-only blocks) bilinear + repeat with a rotated to_uv; the float EXR
     nearest + mirror with to_uv scale (raw false); the same EXR bilinear + clamp with raw true
     (a no-op for float images); a checkerboard with a to_uv shear-free rotate/scale. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="path">
        <integer name="max_depth" value="2"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="36"/>
        <transform name="to_world">
            <lookat origin="0, 0, 9" target="0, 0, 0" up="0, 1, 0"/>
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
        <rgb name="radiance" value="0.8, 0.8, 0.8"/>
    </emitter>
    <emitter type="directional">
        <vector name="direction" value="0.3, -0.2, -1"/>
        <rgb name="irradiance" value="0.5, 0.5, 0.5"/>
    </emitter>

    <!-- top-left: JPEG, bilinear, repeat, rotated uv -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="-1.05, 1.05, 0"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="assets/gray_blocks.jpg"/>
                <string name="filter_type" value="bilinear"/>
                <string name="wrap_mode" value="repeat"/>
                <transform name="to_uv">
                    <rotate z="1" angle="90"/>
                    <scale value="1.3"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <!-- top-right: EXR, nearest, mirror -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="1.05, 1.05, 0"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="assets/float_tex.exr"/>
                <string name="filter_type" value="nearest"/>
                <string name="wrap_mode" value="mirror"/>
                <boolean name="raw" value="false"/>
                <transform name="to_uv">
                    <scale x="1.5" y="2"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <!-- bottom-left: EXR, bilinear, clamp, raw -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="-1.05, -1.05, 0"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="assets/float_tex.exr"/>
                <string name="filter_type" value="bilinear"/>
                <string name="wrap_mode" value="clamp"/>
                <boolean name="raw" value="true"/>
                <transform name="to_uv">
                    <translate value="-0.25, 0.2, 0"/>
                    <scale value="1.4"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <!-- bottom-right: checkerboard -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="1.05, -1.05, 0"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.1, 0.5, 0.8"/>
                <rgb name="color1" value="0.9, 0.6, 0.1"/>
                <transform name="to_uv">
                    <rotate z="1" angle="-15"/>
                    <scale value="2.5, 1.5, 1"/>
                </transform>
            </texture>
        </bsdf>
    </shape>
</scene>
