<!-- Four rectangles textured with the same 32x32 sRGB PNG under a uniform constant
     environment, max_depth 2 (each pixel is close to reflectance x 1): nearest + repeat
     (to_uv scale/translate so it wraps), bilinear + mirror (to_uv scale 2), bilinear + clamp
     (to_uv scale/translate past the edges), nearest + raw (no sRGB linearisation). Texels are
     about 1.5 px, so nearest vs bilinear, texel centres, v orientation (v = 0 is the image's
     top row) and the wrap modes all show. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="path">
        <integer name="max_depth" value="2"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="28"/>
        <transform name="to_world">
            <lookat origin="0, 0, 11.5" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="128"/>
            <integer name="height" value="96"/>
        </film>
    </sensor>

    <emitter type="constant">
        <rgb name="radiance" value="1, 1, 1"/>
    </emitter>

    <!-- top-left: nearest, repeat -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="-1.05, 1.05, 0"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="assets/letters.png"/>
                <string name="filter_type" value="nearest"/>
                <string name="wrap_mode" value="repeat"/>
                <transform name="to_uv">
                    <scale value="1.25"/>
                    <translate value="-0.125, -0.125, 0"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <!-- top-right: bilinear, mirror -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="1.05, 1.05, 0"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="assets/letters.png"/>
                <string name="filter_type" value="bilinear"/>
                <string name="wrap_mode" value="mirror"/>
                <transform name="to_uv">
                    <scale value="2"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <!-- bottom-left: bilinear, clamp -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="-1.05, -1.05, 0"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="assets/letters.png"/>
                <string name="wrap_mode" value="clamp"/>
                <transform name="to_uv">
                    <scale value="1.6"/>
                    <translate value="-0.3, -0.3, 0"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <!-- bottom-right: nearest, raw (sRGB values used as linear) -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="1.05, -1.05, 0"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="bitmap" name="reflectance">
                <string name="filename" value="assets/letters.png"/>
                <string name="filter_type" value="nearest"/>
                <boolean name="raw" value="true"/>
            </texture>
        </bsdf>
    </shape>
</scene>
