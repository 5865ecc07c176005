# seq.c: sequences and streams, for every tool.
cli_lib = static_library('wpcli', 'cli.c', 'seq.c', dependencies : [worldproj_dep])
cli_dep = declare_dependency(link_with : cli_lib, dependencies : [worldproj_dep])

tool_names = ['latlong2cube', 'cube2latlong', 'envgen', 'diffusemap', 'mipcube',
              'fisheye2halfcube', 'envshade', 'envconvert']
tools = []
foreach t : tool_names
  tools += executable(t, t + '.c', dependencies : [cli_dep], install : true)
endforeach
foreach t : ['cube2omnimax', 'cube2persp']
  tools += executable(t, t + '.c', dependencies : [cli_dep], install : true)
endforeach
# What a file is, identified as every tool identifies it.
tools += executable('envinfo', 'envinfo.c', dependencies : [cli_dep], install : true)
