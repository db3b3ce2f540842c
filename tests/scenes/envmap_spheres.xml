<!-- Environment lighting (envmap with scale and a rotation) of four spheres on a disk floor:
     smooth conductor (gold eta/k), roughconductor ggx (copper, alpha 0.2), roughconductor
     beckmann (aluminium, alpha 0.4) and a diffuse sphere. Portrait film with fov_axis
     "smaller" (= x here); the camera's to_world is a rigid rotate/rotate/translate, no lookat.
     Mirror reflections show the envmap's orientation; the rough lobes show the microfacet
     distributions and Fresnel colours. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <integrator type="path"/>

    <sensor type="perspective">
        <float name="fov" value="42"/>
        <string name="fov_axis" value="smaller"/>
        <transform name="to_world">
            <rotate x="1" angle="14"/>
            <rotate y="1" angle="180"/>
            <translate value="0, 1.7, 4.4"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="72"/>
            <integer name="height" value="96"/>
        </film>
    </sensor>

    <emitter type="envmap">
        <string name="filename" value="assets/envmap.exr"/>
        <float name="scale" value="0.8"/>
        <transform name="to_world">
            <rotate y="1" angle="40"/>
        </transform>
    </emitter>

    <shape type="disk">
        <transform name="to_world">
            <scale value="3"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.45, 0.45, 0.45"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="-0.55, 0.5, 0.2"/>
        <float name="radius" value="0.5"/>
        <bsdf type="conductor">
            <rgb name="eta" value="0.143, 0.374, 1.442"/>
            <rgb name="k" value="3.983, 2.385, 1.603"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="0.55, 0.5, 0.2"/>
        <float name="radius" value="0.5"/>
        <bsdf type="roughconductor">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.2"/>
            <rgb name="eta" value="0.200, 0.924, 1.102"/>
            <rgb name="k" value="3.912, 2.452, 2.142"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="0, 1.45, -0.7"/>
        <float name="radius" value="0.5"/>
        <bsdf type="roughconductor">
            <string name="distribution" value="beckmann"/>
            <float name="alpha" value="0.4"/>
            <rgb name="eta" value="1.66, 0.88, 0.52"/>
            <rgb name="k" value="9.2, 6.3, 4.8"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="0, 0.3, 1.2"/>
        <float name="radius" value="0.3"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.8, 0.8"/>
        </bsdf>
    </shape>
</scene>
