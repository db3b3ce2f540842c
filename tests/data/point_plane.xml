<scene version="3.0.0">
    <!-- A diffuse plane lit by one point light, direct lighting only: the radiance at every
         point has the closed form (rho / pi) * I * cos(theta) / r^2. -->
    <integrator type="path">
        <integer name="max_depth" value="2"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="60"/>
        <transform name="to_world">
            <lookat origin="0, 0, 3" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="32"/>
            <integer name="height" value="32"/>
            <rfilter type="box"/>
        </film>
        <sampler type="independent">
            <integer name="sample_count" value="16"/>
        </sampler>
    </sensor>
    <emitter type="point">
        <point name="position" x="0.5" y="0.3" z="1.2"/>
        <rgb name="intensity" value="2, 3, 4"/>
    </emitter>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.5, 0.25"/>
        </bsdf>
    </shape>
</scene>
