<scene version="3.0.0">
    <sensor type="perspective">
        <film type="hdrfilm">
            <integer name="width" value="2000000000"/>
            <integer name="height" value="2000000000"/>
        </film>
    </sensor>
</scene>
