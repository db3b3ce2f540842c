<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_dpeth" value="3"/>
    </integrator>
    <sensor type="perspective"/>
</scene>
