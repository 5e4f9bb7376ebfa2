# systems/: closed-loop systems wiring truth/ and flight/ behind core's system interface.
lincov_mc_add_layer(systems DEPS lincov_mc::truth lincov_mc::flight)
