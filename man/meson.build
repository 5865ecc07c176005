install_man('latlong2cube.1', 'cube2latlong.1', 'envgen.1', 'diffusemap.1', 'mipcube.1',
            'fisheye2halfcube.1', 'envshade.1', 'cube2omnimax.1', 'cube2persp.1')
install_man('envinfo.1')
install_man('envconvert.1')
