<!-- Shared content of filter_box.xml and filter_gauss_wide.xml: a fine checkerboard lit by a
     directional light (direct only) and three thin emissive bars at different angles and a
     disk, at different depths (never coplanar where they cross), seen nearly head-on. Sharp, nearly noise-free edges: the pixel reconstruction filter decides
     how they blur. The including scene supplies the sensor and film. -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="2"/>
    </integrator>

    <emitter type="directional">
        <vector name="direction" value="0.2, -0.3, -1"/>
        <rgb name="irradiance" value="1, 1, 1"/>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="2, 1.5, 1"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.85, 0.85, 0.85"/>
                <rgb name="color1" value="0.05, 0.05, 0.05"/>
                <transform name="to_uv">
                    <scale x="6" y="4.5"/>
                </transform>
            </texture>
        </bsdf>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.025, 1.2, 1"/>
            <translate value="-1.2, 0, 0.30"/>
        </transform>
        <emitter type="area"><rgb name="radiance" value="4, 1, 0.5"/></emitter>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.02, 1.3, 1"/>
            <rotate z="1" angle="35"/>
            <translate value="-0.2, 0, 0.34"/>
        </transform>
        <emitter type="area"><rgb name="radiance" value="0.5, 4, 1"/></emitter>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="1.6, 0.03, 1"/>
            <rotate z="1" angle="-8"/>
            <translate value="0.2, -0.9, 0.38"/>
        </transform>
        <emitter type="area"><rgb name="radiance" value="1, 1, 4"/></emitter>
    </shape>
    <shape type="disk">
        <transform name="to_world">
            <scale value="0.18"/>
            <translate value="1.25, 0.75, 0.42"/>
        </transform>
        <emitter type="area"><rgb name="radiance" value="5, 5, 5"/></emitter>
    </shape>
</scene>
